"""granshock Python readers and figures (Debian's numpy, h5py and matplotlib; run with /usr/bin/python3)."""
