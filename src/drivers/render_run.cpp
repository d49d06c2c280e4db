// SPDX-License-Identifier: MIT
/// @file The synthetic camera over a wedge run (see render_run.hpp).
#include "drivers/run_kind.hpp"
#include "drivers/render_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <regex>
#include <string>

#include "core/provenance.hpp"
#include "core/run_dir.hpp"
#include "core/rng.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "granshock/version.hpp"
#include "md/trajectory.hpp"
#include "track/render.hpp"
#include "drivers/md_wedge.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::wedge {

namespace fs = std::filesystem;

namespace {

// the options' checks, and the frames' interval: the run's own trajectory.h5 (--trajectory, its
// interval) or the run again with a sample per frame (--frame-interval, 1 ms by default)
double frame_interval(const RenderOptions& opt, const fs::path& cfg_path, const fs::path& traj_path,
                      std::int64_t& traj_frames) {
  if (!fs::exists(cfg_path))
    throw IoError(fmt::format(
        "render: '{}' has no config.effective.toml (expected a granshock wedge run directory)",
        opt.md_run.string()));
  if (opt.frames < 1)
    throw ConfigError(fmt::format("--frames: expected at least 1, found {}", opt.frames));
  if (!(opt.frame_interval_s >= 0) || !std::isfinite(opt.frame_interval_s))
    throw ConfigError(fmt::format("--frame-interval: expected a finite time > 0 s, found {}",
                                  opt.frame_interval_s));
  if (!(opt.pixel_size_mm > 0))
    throw ConfigError(fmt::format("--pixel-size: expected > 0 mm, found {}", opt.pixel_size_mm));
  traj_frames = 0;
  if (!opt.from_trajectory) return opt.frame_interval_s > 0 ? opt.frame_interval_s : 1e-3;
  if (!fs::exists(traj_path))
    throw IoError(
        fmt::format("render --trajectory: '{}' does not exist (run the wedge with "
                    "output.trajectory_interval)",
                    traj_path.string()));
  traj_frames = md::trajectory_frames(traj_path);
  if (opt.frames > traj_frames)
    throw ConfigError(fmt::format("--frames: '{}' holds {} frames, {} asked for",
                                  traj_path.string(), traj_frames, opt.frames));
  h5::File tf(traj_path.string(), h5::File::Mode::read);
  // the trajectory must be this run's: another run's (copied in, or a directory reused) drew
  // blank frames, its grains outside this run's view. Only the stopping rule and meta may differ
  if (tf.has_attr("parameters", "config"))
    for (const ConfigChange& ch :
         config_changes(tf.read_attr_string("parameters", "config"), read_text(cfg_path)))
      if (ch.key.rfind("run.", 0) != 0 && ch.key.rfind("meta.", 0) != 0)
        throw IoError(fmt::format(
            "render --trajectory: '{}' was written by another run than '{}': {} = {} there, {} "
            "in the run's config",
            traj_path.string(), cfg_path.string(), ch.key, ch.before, ch.after));
  const double file_s = tf.read_attr_double("parameters", "frame_interval_tau") *
                        tf.read_attr_double("parameters", "tau_s");
  if (opt.frame_interval_s > 0 && std::abs(opt.frame_interval_s - file_s) > 1e-9 * file_s)
    throw ConfigError(fmt::format(
        "--frame-interval: {} s, but '{}' has frames {} s apart (leave it out with --trajectory)",
        opt.frame_interval_s, traj_path.string(), file_s));
  return file_s;
}

/// The synthetic camera's frames and the truth table of every particle in view.
class Camera {
 public:
  Camera(const track::CameraParams& cam, const fs::path& out, std::uint64_t seed, double interval_s)
      : cam_(cam), out_(out), rng_(RngPurpose::camera_noise, seed, 0), interval_s_(interval_s) {}

  /// One frame: frame_NNNNNN.png, and each particle inside it into the truth table.
  void draw(const std::vector<track::CameraParticle>& ps) {
    const auto r0 = std::chrono::steady_clock::now();
    track::Image img = track::render_frame(ps, cam_, rng_);
    // the time between frames travels with each frame: granshock track reads it (a wrong
    // --frame-interval scaled every velocity silently)
    img.text = {{"granshock:frame_interval_s", fmt::format("{:.17g}", interval_s_)},
                {"granshock:time_s", fmt::format("{:.17g}", frame_ * interval_s_)},
                {"Software", "granshock render"}};
    track::write_png(out_ / fmt::format("frame_{:06d}.png", frame_), img);
    for (const auto& p : ps) {
      double px, py;
      cam_.cal.to_pixel(p.x, p.y, px, py);
      if (px < -0.5 || py < -0.5 || px > cam_.width - 0.5 || py > cam_.height - 0.5) continue;
      t_frame_.push_back(frame_);
      t_id_.push_back(p.id);
      t_x_.push_back(p.x);
      t_y_.push_back(p.y);
      t_z_.push_back(p.z);
      t_vx_.push_back(p.vx);
      t_vy_.push_back(p.vy);
      t_px_.push_back(px);
      t_py_.push_back(py);
    }
    ++frame_;
    render_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  }

  /// truth.h5: frame, id, position [sigma], velocity [sigma/s], pixel position of each particle
  void write_truth(double interval_s) const {
    AtomicPath ap(out_ / "truth.h5");
    {
      h5::File f(ap.str(), h5::File::Mode::truncate);
      f.write("frame", t_frame_);
      f.write("id", t_id_);
      f.write("x", t_x_, 1, "sigma");
      f.write("y", t_y_, 1, "sigma");
      f.write("z", t_z_, 1, "sigma");
      f.write("vx", t_vx_, 1, "sigma/s");
      f.write("vy", t_vy_, 1, "sigma/s");
      f.write("x_px", t_px_, 1, "px");
      f.write("y_px", t_py_, 1, "px");
      f.attr("/", "format", "granshock-truth-1");
      f.attr("/", "frame_interval_s", interval_s);
      f.attr("/", "calibration", cam_.cal.toml());
      f.close();  // checked: a failed final write is an error, not a rename
    }
    ap.commit();
  }

  int frames() const { return frame_; }
  double render_seconds() const { return render_s_; }
  double in_view_per_frame() const {
    return frame_ ? static_cast<double>(t_frame_.size()) / frame_ : 0.0;
  }

 private:
  const track::CameraParams& cam_;
  fs::path out_;
  Rng rng_;
  double interval_s_;
  std::vector<std::int64_t> t_frame_;
  std::vector<std::uint64_t> t_id_;
  std::vector<double> t_x_, t_y_, t_z_, t_vx_, t_vy_, t_px_, t_py_;
  int frame_ = 0;
  double render_s_ = 0;
};

}  // namespace

// 1. the frames' source and interval; 2. the wedge config (a window of exactly the frames) and
// the camera; 3. the frames, from the trajectory or from the run again; 4. truth.h5 and
// summary.json.
RenderResult run_render(const RenderOptions& opt) {
  // 1.
  const fs::path cfg_path = opt.md_run / "config.effective.toml";
  const fs::path traj_path = opt.md_run / "trajectory.h5";
  std::int64_t traj_frames = 0;
  const double interval_s = frame_interval(opt, cfg_path, traj_path, traj_frames);
  // 2.
  Config md_cfg = Config::load(cfg_path.string(),
                               {fmt::format("sample.window={:.17g}", opt.frames * interval_s),
                                fmt::format("sample.interval={:.17g}", interval_s),
                                "run.checkpoint_interval=0.0", "output.trajectory_interval=0.0"});
  if (classify(md_cfg) != RunKind::wedge_md)
    throw ConfigError(fmt::format("render: '{}' is {}, not a wedge MD run's", cfg_path.string(),
                                  describe(classify(md_cfg))));
  WedgeConfig wc = parse_wedge_config(md_cfg);
  Config cam_cfg = opt.camera_config.empty()
                       ? Config::parse("", "camera settings", opt.camera_sets)
                       : Config::load(opt.camera_config.string(), opt.camera_sets);
  const track::CameraParams cam =
      track::CameraParams::parse(cam_cfg, opt.pixel_size_mm, wc.units.sigma_m * 1e3);
  cam_cfg.check_unknown();
  fs::create_directories(opt.out);
  write_text_atomic(
      opt.out / "calibration.toml",
      "# written by granshock render: use with granshock track --config\n" + cam.cal.toml());
  write_text_atomic(opt.out / "camera.effective.toml", cam_cfg.effective_toml());
  // 3.
  Camera camera(cam, opt.out, wc.seed, interval_s);
  const double tau = wc.tau();
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json md_summary;
  if (opt.from_trajectory) {  // the last --frames frames of the trajectory
    for (std::int64_t k = traj_frames - opt.frames; k < traj_frames; ++k) {
      const md::TrajectoryFrame fr = md::read_trajectory_frame(traj_path, k);
      std::vector<track::CameraParticle> ps;
      ps.reserve(fr.id.size());
      for (std::size_t i = 0; i < fr.id.size(); ++i)
        ps.push_back({fr.r[i].x, fr.r[i].y, fr.r[i].z, fr.v[i].x / tau, fr.v[i].y / tau,
                      static_cast<std::uint64_t>(fr.id[i])});
      camera.draw(ps);
    }
  } else {
    WedgeRunOptions wo;
    wo.out = opt.out / "md";
    wo.quiet = opt.quiet;
    wo.on_sample = [&](const md::Engine& e, double) {
      std::vector<track::CameraParticle> ps;
      for (std::size_t k = 0; k < e.capacity(); ++k) {
        const auto i = static_cast<std::int32_t>(k);
        if (!e.active(i)) continue;
        const Vec3 r = e.position_at(i, e.time()), v = e.velocity_at(i, e.time());
        ps.push_back({r.x, r.y, r.z, v.x / tau, v.y / tau, e.state(i).id});
      }
      camera.draw(ps);
    };
    md_summary = run_wedge(wc, wo).summary;
  }
  // 4.
  camera.write_truth(interval_s);
  // frames beyond this render's count are an earlier render's (--force over a longer one): a
  // tracker reading the directory would take them as this run's
  static const std::regex frame_name(R"(frame_([0-9]{6})\.png)");
  for (const auto& e : fs::directory_iterator(opt.out)) {
    std::smatch m;
    const std::string n = e.path().filename().string();
    if (std::regex_match(n, m, frame_name) && std::stoi(m[1].str()) >= camera.frames())
      fs::remove(e.path());
  }
  RenderResult res;
  res.frames = camera.frames();
  res.width_px = cam.width, res.height_px = cam.height;
  res.px_per_sigma = cam.cal.px_per_sigma();
  res.particles_in_view_per_frame = camera.in_view_per_frame();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::ordered_json j = provenance("render", std::nullopt, wc.seed);
  j["md_run"] = opt.md_run.string();
  j["frames"] = res.frames;
  j["source"] = opt.from_trajectory ? "trajectory" : "rerun";
  j["frame_interval_s"] = interval_s;
  j["frame_size_px"] = {res.width_px, res.height_px};
  j["bits"] = cam.bits;
  j["pixel_size_mm"] = opt.pixel_size_mm;
  j["px_per_sigma"] = res.px_per_sigma;
  j["particles_in_view_per_frame"] = res.particles_in_view_per_frame;
  j["render_seconds"] = camera.render_seconds();
  j["wall_seconds"] = res.wall_seconds;
  if (opt.from_trajectory) {
    j["trajectory"] = traj_path.string();
    j["trajectory_frames"] = {traj_frames - opt.frames, traj_frames - 1};
    j["outputs"] = {"frame_*.png", "truth.h5", "calibration.toml", "camera.effective.toml",
                    "summary.json"};
  } else {
    j["md_fields"] = (opt.out / "md" / "fields.h5").string();
    j["md_events_per_second"] = md_summary.value("events_per_second", 0.0);
    j["outputs"] = {"frame_*.png",           "truth.h5", "calibration.toml",
                    "camera.effective.toml", "md/",      "summary.json"};
  }
  write_summary(opt.out, j.dump(2) + "\n");
  return res;
}

}  // namespace granshock::wedge
