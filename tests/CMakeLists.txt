find_package(GTest REQUIRED)
set(GRANSHOCK_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
function(granshock_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE granshock_paper granshock_dsmc granshock_continuum granshock_track PNG::PNG TIFF::TIFF
                        GTest::gtest GTest::gtest_main)
  add_dependencies(${name} granshock_implicit)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE GRANSHOCK_TEST_DATA="${GRANSHOCK_TEST_DATA}"
                                             GRANSHOCK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

include(GoogleTest)
granshock_test(unit_tests
  unit/contact_law_test.cpp unit/predict_test.cpp unit/queue_test.cpp unit/config_test.cpp
  unit/theory_test.cpp unit/prism_test.cpp unit/fields_test.cpp unit/shock_test.cpp unit/analysis_test.cpp unit/kinetic_theory_test.cpp unit/track_test.cpp unit/knudsen_test.cpp unit/effective_restitution_test.cpp
  unit/kinetic_wall_test.cpp unit/experiment_test.cpp unit/thin_cell_test.cpp unit/paper_table_test.cpp unit/wedge_analysis_test.cpp unit/ten_moment_test.cpp)
granshock_test(integration_tests
  integration/reference_engine_test.cpp integration/conservation_test.cpp
  integration/eos_test.cpp integration/cooling_test.cpp integration/bounce_test.cpp
  integration/restart_test.cpp integration/wedge_test.cpp integration/continuum_test.cpp
  integration/wall_flux_test.cpp integration/dsmc_test.cpp integration/thin_cell_md_test.cpp)

# The MD engine's own tests (queue, prediction, contact laws, prism, reference engine, conservation,
# EOS, cooling, bounce, restart) linked against the engine alone: the target the sanitizer build
# (GRANSHOCK_SANITIZE, `make test-sanitize`) builds and runs. Not part of the default build (the
# same tests run in unit_tests and integration_tests).
add_executable(md_tests EXCLUDE_FROM_ALL
  unit/queue_test.cpp unit/predict_test.cpp unit/contact_law_test.cpp unit/prism_test.cpp
  integration/reference_engine_test.cpp integration/conservation_test.cpp integration/eos_test.cpp
  integration/cooling_test.cpp integration/bounce_test.cpp integration/restart_test.cpp)
target_link_libraries(md_tests PRIVATE granshock_md GTest::gtest GTest::gtest_main)
target_include_directories(md_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(md_tests PRIVATE GRANSHOCK_TEST_DATA="${GRANSHOCK_TEST_DATA}"
                                            GRANSHOCK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The command line: bad input must give a clear error naming the key, never a crash.
add_test(NAME cli_unknown_key
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 2 "unknown config key.*collision.restitutoin" --
          $<TARGET_FILE:granshock> md ${CMAKE_SOURCE_DIR}/configs/box.toml
          --set collision.restitutoin=0.9 --out ${CMAKE_BINARY_DIR}/test-out/cli)
add_test(NAME cli_bad_value
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 2 "collision.restitution.*expected a number in \\[0, 1\\].*found 1.5" --
          $<TARGET_FILE:granshock> md ${CMAKE_SOURCE_DIR}/configs/box.toml
          --set collision.restitution=1.5 --out ${CMAKE_BINARY_DIR}/test-out/cli-bad-value)
add_test(NAME cli_missing_config
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 2 "config file '/nonexistent.toml': cannot be opened" --
          $<TARGET_FILE:granshock> md /nonexistent.toml --out ${CMAKE_BINARY_DIR}/test-out/cli)
add_test(NAME cli_box_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "box quick OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/box_quick.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR}/configs/box.toml ${CMAKE_BINARY_DIR}/test-out/cli_box)

# Kill a run with SIGKILL after its first checkpoint, resume it, compare with an uninterrupted run.
# The 10-moment continuum on the paper case: the tensor written, the free stream's T_yy u_y^2 kept.
add_test(NAME cli_ten_moment
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "ten moment OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/ten_moment.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/ten-moment)

# trajectory.h5 opens in MDAnalysis (python3-mdanalysis), frame by frame equal to our reader.
add_test(NAME cli_mdanalysis
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "mdanalysis OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mdanalysis.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/mdanalysis)

# fields.xdmf in ParaView's default reader: cell arrays and the velocity vector (skipped without pvpython).
add_test(NAME cli_paraview
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "paraview OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/paraview.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/paraview)

# Every CSV opens with pandas.read_csv and numpy.genfromtxt(names=True); units in a JSON sidecar.
add_test(NAME cli_csv_readers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "csv readers OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/csv_readers.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/csv-readers)

# Issue 37's edges: grids refused before the run, sweeps locked and not overwritten.
add_test(NAME cli_edges
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "edges OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/edges.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/edges)

# Issue 37: kills right after each of the final writes of md (wedge, box), dsmc, the implicit
# continuum and a sweep (GRANSHOCK_KILL_AFTER), each resumed to the uninterrupted run.
add_test(NAME cli_kill_final_writes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "kill final writes OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_final_writes.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/kill-final-writes)

# Issue 37's numbers: config values, CLI options refused where they enter, naming the key; --force
# over another run kind's directory removes the old run's outputs.
add_test(NAME cli_numbers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "numbers OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/numbers.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/numbers)

# A resume from the end-of-run checkpoint writes the outputs without simulating further.
add_test(NAME cli_resume_at_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "resume at the end OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume_at_end.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/resume-at-end)

add_test(NAME cli_kill_and_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "resumed run identical" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_resume.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR}/configs/box.toml ${CMAKE_BINARY_DIR}/test-out/kill_resume)

# The same for a wedge run: fields bit-identical after SIGKILL and --resume.
add_test(NAME cli_wedge_kill_and_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "resumed wedge fields identical" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_resume_wedge.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR}/configs/paper/wedge.toml ${CMAKE_BINARY_DIR}/test-out/kill_resume_wedge)

# profile / compare / shock / streamlines and the wedge figure on a tiny run.
add_test(NAME cli_analysis_commands
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "analysis commands and figure OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/analysis_commands.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/analysis)

# A killed implicit continuum run resumes to the uninterrupted result, bit for bit.
add_test(NAME cli_continuum_kill_and_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "continuum resume OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/continuum_resume.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/continuum-resume)
# granshock continuum on the oblique-shock case, analysed by granshock shock.
add_test(NAME cli_continuum_oblique_shock
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "continuum oblique shock OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/continuum_commands.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/continuum)
# The continuum's inlet is the MD state at the continuum's own inlet plane.
add_test(NAME cli_continuum_inlet
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "continuum inlet checks OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/continuum_inlet.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/continuum-inlet)

# The uniform-stream study (python/granshock/uniform_stream.py): MD against the plate model.
add_test(NAME cli_uniform_stream
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "uniform stream OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/uniform_stream.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/uniform_stream)

# The regime-map driver (theory-matched MD vs continuum over Mach x volume fraction x e).
add_test(NAME cli_regime_map
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "regime map OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/regime_map.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/regime-map)

# MD, DSMC and the continuum over e x nu: the driver on one point.
add_test(NAME cli_three_way
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "three way OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/three_way.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/three-way)

# Every document the code and docs cite is in the repository, section numbers included.
add_test(NAME docs_citations
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "citations OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/citations.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/citations)

# No function in src/ or apps/ over 120 lines without a reason; the checker refuses synthetic
# long functions and accepts a reasoned one.
add_test(NAME docs_function_length
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "function length check OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/function_length.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/function-length)

# The module boundaries of src/modules.toml: no include or link across them; the checker refuses
# synthetic violations.
add_test(NAME docs_module_boundaries
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "include check OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/includes.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/includes)

# Tracking's own tests linked against granshock_track alone, and the check that its dynamic
# libraries hold no PETSc and no MPI (the plugin, which must, is the check's positive control).
add_executable(track_tests unit/track_test.cpp)
target_link_libraries(track_tests PRIVATE granshock_track PNG::PNG TIFF::TIFF GTest::gtest
                      GTest::gtest_main)
target_include_directories(track_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(track_tests PRIVATE GRANSHOCK_TEST_DATA="${GRANSHOCK_TEST_DATA}"
                                               GRANSHOCK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME docs_track_links_no_petsc
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "link check OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/links.sh $<TARGET_FILE:track_tests>
          $<TARGET_FILE:granshock_implicit>)

# Usage errors: exit 2 with the granshock prefix, named.
add_test(NAME cli_usage_errors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "usage errors OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/usage_errors.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/usage-errors)

# A CLI test script: bash tests/cli/SCRIPT GRANSHOCK SRC OUT; passes on exit 0 and, when REGEX is
# not empty, on a line matching REGEX in its output (tests/cli/expect.sh checks both).
function(granshock_cli_test name script out regex)
  add_test(NAME ${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "${regex}" --
            bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script} $<TARGET_FILE:granshock>
            ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/${out})
endfunction()

# A write that runs out of space is an error and replaces nothing
granshock_cli_test(cli_disk_full disk_full.sh disk-full "disk full OK")

# A resume continues the checkpointed system or nothing
granshock_cli_test(cli_resume_checks resume_checks.sh resume-checks "resume checks OK")

# One run per directory, finished runs kept unless --force, stale temporaries cleaned
granshock_cli_test(cli_run_directory run_directory.sh run-directory "run directory OK")

# kill -9 at 10 seeded moments each, box and wedge: identical results, no temporary files
granshock_cli_test(cli_kill_campaign kill_campaign.sh kill-campaign "kill campaign OK")

# 40 random bit flips of a checkpoint: refused, never resumed silently
granshock_cli_test(cli_corrupt_checkpoint corrupt_checkpoint.sh corrupt-checkpoint "corrupt checkpoints OK")

# Runs that never ended (stall watchdog, resting contacts, endless intervals)
granshock_cli_test(cli_stalls_and_limits stalls_and_limits.sh stalls "")

# DSMC of the wedge against the MD of the same config
granshock_cli_test(cli_dsmc dsmc.sh dsmc "dsmc OK")

# cmake --install: the installed executable and package find their configs and scripts
granshock_cli_test(cli_install install.sh install "install OK")

# H5MD trajectories: the specification's structure, resume continuity, energy
granshock_cli_test(cli_trajectory trajectory.sh trajectory "trajectory OK")

# The Python API (pybind11 module + package) with pytest, Debian's interpreter.
add_test(NAME python_api
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/python/tests)
set_tests_properties(python_api PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;GRANSHOCK_BUILD=${CMAKE_BINARY_DIR};OMP_NUM_THREADS=1")

# granshock paper full mode: a failing stage stops the regime map running beside the stages.
add_test(NAME cli_paper_regime_stop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "paper regime stop OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/paper_regime_stop.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/paper-regime-stop)

# granshock paper --quick: the whole reproduction with its report.
add_test(NAME cli_paper_quick
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "paper --quick OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/paper_quick.sh $<TARGET_FILE:granshock>
          ${CMAKE_BINARY_DIR}/test-out/paper-quick)

# Particle tracking against the synthetic camera's truth, and the MD -> render -> track -> fields
# round trip.
add_test(NAME cli_track_roundtrip
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "track round trip OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/track_roundtrip.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/track)
# The frame readers under libFuzzer for a bounded time (clang).
add_test(NAME fuzz_frame_readers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "fuzz OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/test-out/fuzz 20)
add_test(NAME fuzz_config_parser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "fuzz OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/test-out/fuzz-config 20 config)
# the HDF5 readers (fields, merge sums, tracks, snapshots/checkpoints) on well-formed files with
# the wrong content; about 90 s of instrumented compilation, then 30 s of inputs
add_test(NAME fuzz_h5_readers
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "fuzz OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/test-out/fuzz-h5 30 h5)
set_tests_properties(fuzz_h5_readers PROPERTIES TIMEOUT 600)
# the command line's options (tests/fuzz/cli_fuzz.py): 60 s of trials over every subcommand's
# options and config keys with hostile values, exit 0 or 2 with one line, never a crash or a hang
add_test(NAME fuzz_cli_options
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "cli fuzz OK" --
          /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/cli_fuzz.py $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/fuzz-cli 60)
set_tests_properties(fuzz_cli_options PROPERTIES TIMEOUT 400)

# Replicas and sweeps under mpirun -n 2; needs Open MPI (scripts/install-deps.sh).
add_test(NAME cli_mpi_ensemble
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh 0 "mpi ensemble OK" --
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_ensemble.sh $<TARGET_FILE:granshock>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-out/mpi)
set_tests_properties(cli_mpi_ensemble PROPERTIES RUN_SERIAL TRUE)

# docs/formats.md's "bring your own data" example, run as written: compare and shock on it
granshock_cli_test(doc_formats_example doc_formats_example.sh doc-formats "formats example OK")
set_tests_properties(doc_formats_example PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;GRANSHOCK_BUILD=${CMAKE_BINARY_DIR}")
