// SPDX-License-Identifier: MIT
/// @file `granshock track`, `fields` and `render`: thin shells over src/track and
/// src/drivers/render_run.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "options.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/run_dir.hpp"
#include "parallel/parallel.hpp"
#include "core/io.hpp"
#include "fields/merge.hpp"
#include "track/image.hpp"
#include "track/tracking.hpp"
#include "drivers/ensemble.hpp"
#include "drivers/render_run.hpp"

namespace granshock::app {

namespace {

// granshock track
void add_track_subcommand(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::vector<std::string> frames, sets;
    std::string config, out, origin;
    double pixel = NAN, interval = NAN, rotation = NAN, sigma = NAN;
    bool quiet = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand(
      "track", "Particle tracking: camera frames (PNG/TIFF) -> tracks.h5 with velocities");
  c->add_option("frames", o->frames,
                "frame files, directories or glob patterns (8/16-bit grayscale PNG or TIFF, "
                "multi-page TIFF too)")
      ->required();
  c->add_option("--pixel-size", o->pixel,
                "pixel size [mm/px] (overrides [calibration] pixel_size); without it and without "
                "a [calibration], positions are in pixels");
  c->add_option("--frame-interval", o->interval,
                "time between frames [s] (default: the one the frames record, as granshock "
                "render's do; required for other frames)");
  c->add_option("--origin-px", o->origin,
                "X,Y: pixel position of the wedge tip (overrides [calibration] origin_px)");
  c->add_option("--rotation", o->rotation,
                "camera rotation [deg] (overrides [calibration] rotation_deg)");
  c->add_option("--sigma", o->sigma,
                "particle diameter [mm] (overrides [calibration] sigma; default 1.2)");
  c->add_option("--config", o->config,
                "TOML with [calibration] (pixel_size, sigma, origin_px, rotation_deg), "
                "[detect] and [link]; granshock render writes calibration.toml");
  c->add_option("--set", o->sets, "override a config key: section.key=value (repeatable)")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("-o,--out", o->out, "output directory")->required();
  c->add_flag("--quiet", o->quiet, "no progress line");
  c->add_flag("--force", o->force, "Replace a finished run in --out DIR (otherwise refused)");
  c->callback([o, &run] {
    run = [o] {
      Config cfg = o->config.empty() ? Config::parse("", "track settings", o->sets)
                                     : Config::load(o->config, o->sets);
      // no pixel size at all: track in pixels, as trackpy does (x, y in px, nothing in metres)
      const bool in_pixels = !std::isfinite(o->pixel) && !cfg.has_table("calibration");
      track::TrackOptions opt =
          track::parse_track_config(cfg, std::isfinite(o->pixel) ? o->pixel : 0.1, o->interval);
      if (std::isfinite(o->pixel)) {
        if (!(o->pixel > 0))
          throw ConfigError(fmt::format("--pixel-size: expected > 0 mm, found {}", o->pixel));
        opt.cal.pixel_size_mm = o->pixel;
      }
      if (!o->origin.empty()) {
        const auto v = parse_numbers(o->origin, 2, "--origin-px", "X,Y in pixels");
        opt.cal.origin_x_px = v[0];
        opt.cal.origin_y_px = v[1];
      }
      if (std::isfinite(o->rotation)) opt.cal.rotation_deg = o->rotation;
      if (std::isfinite(o->sigma)) {
        if (!(o->sigma > 0))
          throw ConfigError(fmt::format("--sigma: expected > 0 mm, found {}", o->sigma));
        opt.cal.sigma_mm = o->sigma;
      }
      if (in_pixels) {
        opt.cal.in_pixels = true;
        opt.cal.pixel_size_mm = opt.cal.sigma_mm;  // px_per_sigma() = 1: "sigma" reads as px
      }
      cfg.check_unknown();
      opt.quiet = o->quiet;
      const auto frames = track::expand_frame_args(o->frames);
      claim_run_directory(o->out, o->force ? RunDirMode::force : RunDirMode::fresh);
      const auto s = track::run_track(frames, opt, o->out);
      fmt::print(
          "granshock track: {} frames, {:.1f} features/frame, {} tracks (median {} frames), "
          "localisation "
          "~{:.4f} px; {:.0f} frames/s detection; wrote {}/tracks.h5\n",
          s.frames, s.features_per_frame_mean, s.tracks, s.median_track_length_frames,
          s.localisation_error_px, s.detection_frames_per_second, o->out);
    };
  });
}

// granshock fields
void add_fields_subcommand(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::vector<std::string> in;
    std::string out, extent, wedge_from, grid;
    double bin = 1.0, gap = 1.6;
    int blocks = 10;
    bool merge = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("fields",
                         "Fields from tracks.h5 (the MD's schema and accumulator), or --merge "
                         "fields of replicas exactly");
  c->add_option("inputs", o->in,
                "tracks.h5 from granshock track; with --merge: fields.h5 files or run "
                "directories")
      ->required();
  c->add_flag("--merge", o->merge,
              "add the raw sums of the inputs (one block per input) into one fields.h5");
  c->add_option("--grid", o->grid, "X0,X1,Y0,Y1,BIN [sigma]: --extent and --bin in one");
  c->add_option("--bin", o->bin, "bin size [sigma] (default 1)");
  c->add_option("--extent", o->extent,
                "X0,X1,Y0,Y1 [sigma] (default: the tracks' bounding box, whole bins)");
  c->add_option("--gap", o->gap, "cell depth for the volume fraction [sigma] (default 1.6)");
  c->add_option("--blocks", o->blocks, "blocks for the standard errors (default 10)");
  c->add_option("--wedge-from", o->wedge_from,
                "a config.effective.toml whose [wedge] is recorded (for compare regions)");
  c->add_option("-o,--out", o->out, "output directory")->required();
  c->add_flag("--force", o->force, "Replace finished fields in --out DIR (otherwise refused)");
  c->callback([o, &run] {
    run = [o] {
      // NaN, inf and non-positive sizes pass CLI11's parsing: refuse them here (a
      // negative gap wrote negative volume fractions)
      for (const auto& [name, v] : {std::pair{"--bin", o->bin}, std::pair{"--gap", o->gap}})
        if (!(v > 0) || !std::isfinite(v))
          throw ConfigError(
              fmt::format("fields {}: expected a positive size [sigma], found {}", name, v));
      if (o->blocks < 1)
        throw ConfigError(fmt::format("fields --blocks: expected at least 1, found {}", o->blocks));
      claim_run_directory(o->out, o->force ? RunDirMode::force : RunDirMode::fresh);
      if (o->merge) {
        std::vector<fields::RawFields> raws;
        std::vector<std::string> sources;
        for (const auto& p : o->in) {
          const std::string f = std::filesystem::is_directory(p)
                                    ? (std::filesystem::path(p) / "fields.h5").string()
                                    : p;
          raws.push_back(fields::read_raw(f));
          sources.push_back(f);
        }
        const auto acc = fields::merge_by_input(raws);
        std::filesystem::create_directories(o->out);
        double window = 0;  // the inputs' windows add up (a 2 s and a 0.2 s run gave 4.0 s)
        for (const auto& r : raws) window += r.window_s;
        fields::write_merged((std::filesystem::path(o->out) / "fields.h5").string(), acc, raws[0],
                             sources, window);
        fmt::print("granshock fields --merge: {} inputs, {} x {} bins; wrote {}/fields.h5\n",
                   raws.size(), acc.grid().nx, acc.grid().ny, o->out);
        return;
      }
      if (o->in.size() != 1)
        throw ConfigError("fields: give one tracks.h5 (or --merge with several fields files)");
      if (!o->grid.empty()) {
        const auto v = parse_numbers(o->grid, 5, "--grid", "X0,X1,Y0,Y1,BIN in sigma");
        o->extent = fmt::format("{},{},{},{}", v[0], v[1], v[2], v[3]);
        o->bin = v[4];
      }
      track::TrackFieldsOptions opt;
      opt.bin = o->bin;
      opt.gap = o->gap;
      opt.blocks = o->blocks;
      if (o->blocks < 2)
        throw ConfigError(fmt::format("--blocks: expected at least 2, found {}", o->blocks));
      if (!o->extent.empty()) {
        const auto v = parse_numbers(o->extent, 4, "--extent", "X0,X1,Y0,Y1 in sigma");
        opt.x0 = v[0];
        opt.x1 = v[1];
        opt.y0 = v[2];
        opt.y1 = v[3];
      }
      if (!o->wedge_from.empty()) opt.solid_config = read_text(o->wedge_from);
      const auto s = track::track_fields(o->in[0], opt, o->out);
      fmt::print(
          "granshock fields: {} frames, {} features with velocities, {} x {} bins; wrote "
          "{}/fields.h5 "
          "(in-plane only)\n",
          s["frames"].get<std::int64_t>(), s["features_used"].get<std::size_t>(),
          s["grid"]["nx"].get<int>(), s["grid"]["ny"].get<int>(), o->out);
    };
  });
}

// granshock render
void add_render_subcommand(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<wedge::RenderOptions>();
  auto* c = app.add_subcommand(
      "render", "Synthetic camera: frames of a wedge MD run, with the truth beside them");
  c->add_option(
       "md_run", o->md_run,
       "wedge run directory (its config.effective.toml is run again, or its trajectory.h5 drawn)")
      ->required();
  c->add_option("--frames", o->frames, "number of frames")->required();
  c->add_option("--frame-interval", o->frame_interval_s,
                "time between frames [s] (default 0.001; with --trajectory, the file's)");
  c->add_flag("--trajectory", o->from_trajectory,
              "draw the last --frames frames of md_run/trajectory.h5 (a run with "
              "output.trajectory_interval) instead of "
              "running the config again");
  c->add_option("--pixel-size", o->pixel_size_mm,
                "pixel size [mm/px] (default 0.1: 12 px per sigma)");
  c->add_option("--config", o->camera_config,
                "TOML with [camera]: width, height, bits, center, spot, spot_width, "
                "blur, peak, background, gain, read_noise, exposure, dark_particles, rotation_deg");
  c->add_option("--set", o->camera_sets, "override a camera key: camera.key=value (repeatable)")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("-o,--out", o->out, "frame directory")->required();
  c->add_flag("--quiet", o->quiet, "no progress line");
  auto force = std::make_shared<bool>(false);
  c->add_flag("--force", *force, "Replace finished frames in --out DIR (otherwise refused)");
  c->callback([o, force, &run] {
    run = [o, force] {
      claim_run_directory(o->out, *force ? RunDirMode::force : RunDirMode::fresh);
      const auto s = wedge::run_render(*o);
      fmt::print(
          "granshock render: {} frames of {} x {} px ({:.1f} px per sigma), {:.1f} particles in "
          "view; "
          "wrote {}/frame_*.png, truth.h5, calibration.toml\n",
          s.frames, s.width_px, s.height_px, s.px_per_sigma, s.particles_in_view_per_frame,
          o->out.string());
    };
  });
}

}  // namespace

void add_track_commands(CLI::App& app, std::function<void()>& run) {
  add_track_subcommand(app, run);
  add_fields_subcommand(app, run);
  add_render_subcommand(app, run);
}

void add_sweep_command(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string config, out;
    std::vector<std::string> params, sets;
    bool resume = false, quiet = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand(
      "sweep", "Parameter sweep (Cartesian product of --param), points spread over MPI ranks");
  c->add_option("config", o->config, "TOML config (wedge MD, continuum or homogeneous MD)")
      ->required();
  c->add_option("--param", o->params, "section.key=v1,v2,... (repeatable; the product of all)")
      ->required()
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("--set", o->sets,
                "override a config key for every point: section.key=value (repeatable)")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("-o,--out", o->out, "output directory: point-NNN/, sweep.json, sweep.csv")
      ->required();
  c->add_flag("--resume", o->resume, "keep finished points; rerun lost and failed ones");
  c->add_flag("--force", o->force, "replace a finished sweep in --out");
  c->add_flag("--quiet", o->quiet, "no per-point lines");
  c->callback([o, &run] {
    run = [o] {
      // the run-directory contract (core/run_dir.hpp): one sweep at a time holds --out (rank 0
      // takes the lock for all ranks), and a finished sweep (its sweep.json) is not overwritten
      // without --resume or --force
      if (parallel::rank() == 0) {
        if (!o->resume && !o->force &&
            std::filesystem::exists(std::filesystem::path(o->out) / "sweep.json"))
          throw ConfigError(fmt::format(
              "sweep: '{}' holds a finished sweep (sweep.json); --resume continues it, --force "
              "replaces it",
              o->out));
        claim_run_directory(o->out, o->resume  ? RunDirMode::resume
                                    : o->force ? RunDirMode::force
                                               : RunDirMode::fresh);
      }
      const auto s = wedge::run_sweep({o->config, o->sets, o->out, o->quiet, o->resume}, o->params);
      if (s.root)
        fmt::print(
            "granshock sweep: {} points ({} done, {} failed, {} lost) on {} rank(s) in {:.1f} s; "
            "wrote "
            "{}/sweep.json, sweep.csv\n",
            s.points, s.done, s.failed, s.lost, s.ranks, s.wall_seconds, o->out);
      // a sweep that produced nothing is a failure (exit 2: each point's own cause, bad input or
      // physics, is in sweep.json); partial failures are in sweep.json
      if (s.root && s.done == 0 && s.points > 0)
        throw IoError(fmt::format(
            "sweep: none of the {} points finished ({} failed, {} lost); the errors are in "
            "{}/sweep.json",
            s.points, s.failed, s.lost, o->out));
    };
  });
}

}  // namespace granshock::app
