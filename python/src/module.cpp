// SPDX-License-Identifier: MIT
/// @file The compiled core of the Python package `granshock`: the same library
/// functions the CLI calls, with the GIL released while they run. Results come back as Python
/// objects (summary.json's content as a dict); granshock's errors become ValueError (bad config
/// or input: the CLI's exit 2), OSError (files) and RuntimeError (a simulation that failed).
/// The pure-Python side (python/granshock/__init__.py) wraps these with keyword arguments and
/// adds the readers.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "continuum/implicit.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "fields/analysis.hpp"
#include "granshock/version.hpp"
#include "core/h5.hpp"
#include "core/resources.hpp"
#include "fields/accumulator.hpp"
#include "grains/effective_restitution.hpp"
#include "md/engine.hpp"
#include "md/init.hpp"
#include "md/run.hpp"
#include "md/state_io.hpp"
#include "track/detect.hpp"
#include "track/image.hpp"
#include "track/link.hpp"
#include "analysis/wedge_analysis.hpp"
#include "drivers/run_kind.hpp"
#include "paper/regime_map.hpp"
#include "drivers/continuum_run.hpp"
#include "drivers/dsmc_run.hpp"
#include "core/run_dir.hpp"
#include "drivers/md_wedge.hpp"
#include "setups/wedge/wedge.hpp"

namespace py = pybind11;
using namespace granshock;

namespace {
// the run-directory contract of the command line (core/run_dir.hpp): a finished run is replaced
// only with force=True, a busy directory refused, the lock held for the one run
RunDirMode run_dir_mode(bool resume, bool force) {
  return resume ? RunDirMode::resume : force ? RunDirMode::force : RunDirMode::fresh;
}

py::object to_py(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json run_md(const std::string& config, const std::string& out,
                      const std::vector<std::string>& sets, bool quiet, bool resume) {
  Config cfg = Config::load(config, sets);
  const wedge::RunKind kind =
      wedge::require_kind(cfg, {wedge::RunKind::box_md, wedge::RunKind::wedge_md}, config, true);
  if (kind == wedge::RunKind::wedge_md)
    return wedge::run_wedge(wedge::parse_wedge_config(cfg), {out, quiet, resume, {}}).summary;
  const md::MdConfig mc = md::parse_md_config(cfg);
  md::RunOptions ro;
  ro.out = out;
  ro.resume = resume;
  ro.quiet = quiet;
  return md::run_md(mc, ro);
}
/// A homogeneous MD system held in memory (granshock.md.Simulation): the engine `granshock md`
/// builds, advanced by the caller. Event-driven particles are brought to the current time only at
/// the end of each `run`, so the arrays are copies taken then, not views of the engine's memory.
class Simulation {
 public:
  Simulation(const std::string& config, bool is_text, const std::vector<std::string>& sets) {
    Config cfg = is_text ? Config::parse(config, "<dict given to granshock.md.Simulation>", sets)
                         : Config::load(config, sets);
    const wedge::RunKind kind = wedge::require_kind(
        cfg, {wedge::RunKind::box_md, wedge::RunKind::wedge_md}, is_text ? "<dict>" : config, true);
    if (kind == wedge::RunKind::wedge_md)
      throw ConfigError(fmt::format(
          "{}: a wedge config; granshock.md.run(config, out) runs it (its inflow, sampling "
          "and outlet belong to the wedge driver)",
          is_text ? "<dict>" : config));
    cfg_ = md::parse_md_config(cfg);
    std::vector<md::ParticleState> particles;
    double t0 = 0;
    if (cfg_.initial.lattice == md::InitialParams::Lattice::snapshot) {
      const auto L = md::load_snapshot(cfg_.initial.snapshot, cfg_.initial.allow_modified);
      particles = L.particles;
      t0 = L.time;
    } else {
      particles = md::initial_particles(cfg_);
    }
    engine_ = std::make_unique<md::Engine>(cfg_.spec, particles, t0);
    engine_->resync();
    const double overlap = engine_->max_overlap();
    if (overlap > 1e-9)
      throw ConfigError(fmt::format(
          "initial: the initial particles overlap by up to {:.3g} sigma; a hard-sphere start "
          "needs every pair at least one diameter apart",
          overlap));
  }
  /// Advance to simulated time `until` [tau] or by `collisions` pair collisions per particle,
  /// whichever comes first; Ctrl-C stops at the next heartbeat and raises KeyboardInterrupt.
  void run(double until, double collisions) {
    if (std::isnan(until) || std::isnan(collisions) || collisions < 0)
      throw ConfigError(
          fmt::format("Simulation.run: until must be a time and collisions >= 0 (got until = {}, "
                      "collisions = {})",
                      until, collisions));
    if (until < engine_->time())
      throw ConfigError(
          fmt::format("Simulation.run: until = {} tau is before the current time {} tau", until,
                      engine_->time()));
    if (std::isinf(until) && std::isinf(collisions))
      throw ConfigError(
          "Simulation.run: give until (a time in tau) or collisions (per particle); with neither "
          "it never ends");
    const double n = static_cast<double>(engine_->count());
    const double limit = std::isfinite(collisions)
                             ? static_cast<double>(engine_->stats().pair_collisions) +
                                   std::ceil(collisions * n / 2.0)
                             : std::numeric_limits<double>::infinity();
    engine_->set_collision_limit(limit < 1.8e19 ? static_cast<std::uint64_t>(limit)
                                                : std::numeric_limits<std::uint64_t>::max());
    bool interrupted = false;
    engine_->set_heartbeat([&](md::Engine& e) {
      py::gil_scoped_acquire hold;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        e.stop();
      }
    });
    {
      py::gil_scoped_release free;
      engine_->run_until(until);
    }
    engine_->set_heartbeat(nullptr);
    engine_->set_collision_limit(std::numeric_limits<std::uint64_t>::max());
    if (interrupted) throw py::error_already_set();
  }
  double time() const { return engine_->time(); }
  std::size_t count() const { return engine_->count(); }
  /// One (N, 3) array of the active particles' positions, velocities or spins, in slot order.
  py::array_t<double> vectors(int which) const {
    py::array_t<double> a(
        {static_cast<py::ssize_t>(engine_->count()), static_cast<py::ssize_t>(3)});
    auto m = a.mutable_unchecked<2>();
    py::ssize_t k = 0;
    for (std::size_t s = 0; s < engine_->capacity(); ++s) {
      const auto i = static_cast<std::int32_t>(s);
      if (!engine_->active(i)) continue;
      const md::ParticleState p = engine_->state(i);
      const Vec3& v = which == 0 ? p.r : which == 1 ? p.v : p.w;
      m(k, 0) = v.x, m(k, 1) = v.y, m(k, 2) = v.z;
      ++k;
    }
    return a;
  }
  py::array_t<std::uint64_t> ids() const {
    py::array_t<std::uint64_t> a(static_cast<py::ssize_t>(engine_->count()));
    auto m = a.mutable_unchecked<1>();
    py::ssize_t k = 0;
    for (std::size_t s = 0; s < engine_->capacity(); ++s)
      if (engine_->active(static_cast<std::int32_t>(s)))
        m(k++) = engine_->state(static_cast<std::int32_t>(s)).id;
    return a;
  }
  py::dict thermo() const {
    const md::Temperatures t = md::temperatures(*engine_);
    const md::EngineStats& st = engine_->stats();
    const double n = static_cast<double>(std::max<std::size_t>(engine_->count(), 1));
    py::dict d;
    d["time"] = engine_->time();
    d["T_trans"] = t.trans;
    d["T_rot"] = t.rot;
    d["energy_mechanical"] = engine_->mechanical_energy();
    d["energy_dissipated"] = st.dissipated;
    d["pair_collisions"] = st.pair_collisions;
    d["wall_collisions"] = st.wall_collisions;
    d["collisions_per_particle"] = 2.0 * static_cast<double>(st.pair_collisions) / n;
    d["events"] = st.events;
    d["max_overlap"] = engine_->max_overlap();
    d["units"] = "time [tau], T [m sigma^2/tau^2], energies [m sigma^2/tau^2], overlap [sigma]";
    return d;
  }
  py::dict box() const {
    const auto& sp = engine_->spec();
    py::dict d;
    d["lo"] = std::vector<double>{sp.box_lo.x, sp.box_lo.y, sp.box_lo.z};
    d["hi"] = std::vector<double>{sp.box_hi.x, sp.box_hi.y, sp.box_hi.z};
    d["periodic"] = std::vector<bool>{sp.periodic[0], sp.periodic[1], sp.periodic[2]};
    return d;
  }
  void write_snapshot(const std::string& path) const { md::write_snapshot(path, *engine_, cfg_); }
  /// The present state coarse-grained on square x-y bins of about `bin` sigma (the box's x and y
  /// lengths divided into whole bins, at least 2 each way) over the box's whole depth in z: one
  /// sample, binned as `granshock md` and the wedge bin theirs (fields::Accumulator, the same
  /// schema), written to `path` (fields.h5 and fields.xdmf beside it) by the library's writer. The
  /// collisional pressure is a flux over time and not in one sample: left out, and named in
  /// `lacks`.
  void write_fields(const std::string& path, double bin) const {
    if (!(bin > 0) || !std::isfinite(bin))
      throw ConfigError(
          fmt::format("Simulation.fields: bin: expected a finite size > 0 sigma, found {}", bin));
    const Vec3 lo = cfg_.spec.box_lo, hi = cfg_.spec.box_hi;
    fields::Grid2D g;
    const double nx = std::ceil((hi.x - lo.x) / bin - 1e-9),
                 ny = std::ceil((hi.y - lo.y) / bin - 1e-9);
    require_memory(
        std::max(nx, 1.0) * std::max(ny, 1.0) * fields::Accumulator::kQuantities * 8.0 * 3,
        fmt::format("Simulation.fields(bin = {}): a {} x {} grid", bin, nx, ny));
    g.nx = std::max(2, static_cast<int>(nx));  // a fields file has at least 2 bins each way
    g.ny = std::max(2, static_cast<int>(ny));
    g.x0 = lo.x;
    g.y0 = lo.y;
    g.dx = (hi.x - lo.x) / g.nx;
    g.dy = (hi.y - lo.y) / g.ny;
    fields::Accumulator acc(g, 1);
    acc.add_sample(0);
    for (std::size_t s = 0; s < engine_->capacity(); ++s) {
      const auto i = static_cast<std::int32_t>(s);
      if (!engine_->active(i)) continue;
      const Vec3 r = engine_->position_at(i, engine_->time()),
                 v = engine_->velocity_at(i, engine_->time());
      acc.add_particle(0, r.x, r.y, v);
    }
    fields::FinalizeParams fp;
    fp.gap = hi.z - lo.z;
    fp.diameter = cfg_.spec.diameter;
    fp.mass = cfg_.spec.mass;
    fp.restitution = cfg_.spec.pair_law.e;
    // a box without [units] in reduced units (sigma, tau, the grain's mass m), labelled so;
    // with [units], SI like every run's fields (the default sigma and tau labelled m/s before)
    const bool si = cfg_.units.given;
    const double tau = cfg_.units.time_unit();
    fp.velocity_unit = si ? cfg_.units.velocity_unit() : 1.0;
    fp.pressure_unit = si ? cfg_.units.mass_kg / (cfg_.units.sigma_m * tau * tau) : 1.0;
    fp.sigma_m = si ? cfg_.units.sigma_m : 0.0;
    fields::FieldSet fs = acc.finalize(fp);
    if (!si) fields::relabel_reduced(fs);
    std::erase_if(fs.fields,
                  [](const fields::Field& f) { return f.name == "pressure_collisional"; });
    fields::WriteExtras ex;
    ex.attrs = {
        {"lacks", "pressure_collisional"},
        {"lacks_reason", "one sample of the state: the collisional stress is a flux over time"}};
    fields::write_fields(
        path, fs, cfg_.effective_toml,
        fmt::format("granshock.md.Simulation.fields at t = {:.17g} tau", engine_->time()), 0.0, 1.0,
        ex);
  }
  const std::string& effective_config() const { return cfg_.effective_toml; }

 private:
  md::MdConfig cfg_;
  std::unique_ptr<md::Engine> engine_;
};

track::Image image_of(py::array_t<float, py::array::c_style | py::array::forcecast> a) {
  if (a.ndim() != 2)
    throw ConfigError(fmt::format(
        "granshock.track.locate: a frame is a 2-D array (rows, columns); got {} dimensions",
        a.ndim()));
  track::Image img;
  img.height = static_cast<int>(a.shape(0));
  img.width = static_cast<int>(a.shape(1));
  img.bits = 16;
  img.pixels.assign(a.data(), a.data() + a.size());
  for (float v : img.pixels)
    if (!std::isfinite(v))
      throw ConfigError("granshock.track.locate: the frame holds a NaN or infinite pixel");
  return img;
}
}  // namespace

PYBIND11_MODULE(_granshock, m) {
  m.doc() = "granshock's compiled core: MD, continuum, comparisons (see help(granshock))";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const SimulationError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  m.attr("__version__") = kVersion;
  m.attr("git") = kGitDescribe;
  m.def(
      "run_md",
      [](const std::string& config, const std::string& out, const std::vector<std::string>& sets,
         bool quiet, bool resume, bool force) {
        nlohmann::json s;
        {
          py::gil_scoped_release free;
          const RunDirLock lock(out, run_dir_mode(resume, force));
          s = run_md(config, out, sets, quiet, resume);
        }
        return to_py(s);
      },
      py::arg("config"), py::arg("out"), py::arg("sets") = std::vector<std::string>{},
      py::arg("quiet") = true, py::arg("resume") = false, py::arg("force") = false,
      "`granshock md CONFIG --out OUT --set ...`: returns summary.json as a dict");
  m.def(
      "run_continuum",
      [](const std::string& config, const std::string& out, const std::vector<std::string>& sets,
         bool quiet, bool resume, bool force) {
        nlohmann::json s;
        {
          py::gil_scoped_release free;
          const RunDirLock lock(out, run_dir_mode(resume, force));
          Config cfg = Config::load(config, sets);
          wedge::require_kind(cfg, {wedge::RunKind::continuum}, config, true);
          s = nlohmann::json::parse(
              wedge::run_continuum(cfg, out, quiet, false, resume).summary.dump());
        }
        return to_py(s);
      },
      py::arg("config"), py::arg("out"), py::arg("sets") = std::vector<std::string>{},
      py::arg("quiet") = true, py::arg("resume") = false, py::arg("force") = false,
      "`granshock continuum CONFIG --out OUT --set ...`: returns summary.json as a dict");
  m.def(
      "regime_map",
      [](const std::string& configs, const std::string& out, const std::vector<double>& mach,
         const std::vector<double>& nu, const std::vector<double>& e, double window, double cell,
         double kn_max, int jobs, bool resume) {
        nlohmann::ordered_json j;
        {
          py::gil_scoped_release free;
          j = wedge::run_regime_map(
              {configs, out, mach, nu, e, window, cell, kn_max, jobs, resume});
        }
        return to_py(nlohmann::json::parse(j.dump()));
      },
      py::arg("configs"), py::arg("out"), py::arg("mach"), py::arg("nu"), py::arg("e"),
      py::arg("window") = 2.0, py::arg("cell") = 2.0, py::arg("kn_max") = 0.1, py::arg("jobs") = 1,
      py::arg("resume") = false,
      "The regime map (paper/regime_map.hpp) in this process: the MD sweep, each point's "
      "continuum run and window comparison; returns regime.json as a dict (no figure)");
  m.def(
      "run_dsmc",
      [](const std::string& config, const std::string& out, const std::vector<std::string>& sets,
         bool quiet, bool force) {
        nlohmann::json s;
        {
          py::gil_scoped_release free;
          const RunDirLock lock(out, run_dir_mode(false, force));
          Config cfg = Config::load(config, sets);
          wedge::require_kind(cfg, {wedge::RunKind::dsmc}, config, true);
          s = nlohmann::json::parse(wedge::run_dsmc(cfg, out, quiet).summary.dump());
        }
        return to_py(s);
      },
      py::arg("config"), py::arg("out"), py::arg("sets") = std::vector<std::string>{},
      py::arg("quiet") = true, py::arg("force") = false,
      "`granshock dsmc CONFIG --out OUT --set ...`: returns summary.json as a dict");
  m.def(
      "compare",
      [](const std::string& a, const std::string& b, const std::string& region, double kn_max,
         const std::vector<double>& wedge_given, double distance, double tip_radius) {
        nlohmann::ordered_json j;
        {
          py::gil_scoped_release free;
          std::string cfg;
          const auto fa = fields::read_fields(a, &cfg);
          const auto fb = fields::read_fields(b);
          const auto w = wedge::wedge_given_or_recorded(wedge_given, cfg, "wedge");
          j = wedge::compare_files({a, b, region, distance, tip_radius, kn_max, ""}, w.get(), fa,
                                   fb)
                  .report;
        }
        return to_py(j);
      },
      py::arg("a"), py::arg("b"), py::arg("region") = "all", py::arg("kn_max") = 0.0,
      py::arg("wedge") = std::vector<double>{}, py::arg("distance") = 5.0,
      py::arg("tip_radius") = 5.0,
      "`granshock compare A B --region R [--kn-max K] [--wedge H,ANGLE,X]`: compare.json as a "
      "dict");
  m.def(
      "shock",
      [](const std::string& path, const std::vector<double>& wedge_given, double y0) {
        nlohmann::ordered_json j;
        {
          py::gil_scoped_release free;
          std::string cfg;
          const auto fs = fields::read_fields(path, &cfg);
          const auto w = wedge::wedge_given_or_recorded(wedge_given, cfg, "wedge");
          j = wedge::shock_report(path, fs, w.get(), y0, -20, 5.0 / 3.0);
        }
        return to_py(j);
      },
      py::arg("path"), py::arg("wedge") = std::vector<double>{}, py::arg("rows") = -70.0,
      "`granshock shock FIELDS [--wedge H,ANGLE,X] [--rows Y0]`: shock.json as a dict");
  m.def(
      "effective_restitution",
      [](double e, double mu, double beta0, int samples, std::uint64_t seed) {
        const auto r = grains::effective_restitution({e, mu, beta0}, samples, seed);
        py::dict d;
        d["e_eff"] = r.e_eff;
        d["stderr"] = r.stderr_;
        d["rotational_ratio"] = r.rotational_ratio;
        d["samples"] = r.samples;
        return d;
      },
      py::arg("restitution"), py::arg("friction"), py::arg("tangential_restitution"),
      py::arg("samples") = 200000, py::arg("seed") = 2002,
      "e_eff of rough frictional grains (docs/theory.md 10)");
  py::class_<Simulation>(m, "Simulation")
      .def(py::init<const std::string&, bool, const std::vector<std::string>&>(), py::arg("config"),
           py::arg("is_text"), py::arg("sets"))
      .def("run", &Simulation::run, py::arg("until"), py::arg("collisions"))
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("count", &Simulation::count)
      .def("positions", [](const Simulation& s) { return s.vectors(0); })
      .def("velocities", [](const Simulation& s) { return s.vectors(1); })
      .def("spins", [](const Simulation& s) { return s.vectors(2); })
      .def("ids", &Simulation::ids)
      .def("thermo", &Simulation::thermo)
      .def("box", &Simulation::box)
      .def("write_snapshot", &Simulation::write_snapshot, py::arg("path"))
      .def("write_fields", &Simulation::write_fields, py::arg("path"), py::arg("bin"))
      .def_property_readonly("effective_config", &Simulation::effective_config);
  m.def(
      "locate",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> frame,
         const py::dict& opts) {
        const track::Image img = image_of(frame);
        track::DetectParams p;
        p.diameter = opts["diameter"].cast<int>();
        p.noise_size = opts["noise_size"].cast<double>();
        p.smoothing_size = opts["smoothing_size"].cast<int>();
        p.separation = opts["separation"].cast<int>();
        p.threshold = opts["threshold"].cast<double>();
        p.minmass = opts["minmass"].cast<double>();
        p.maxsize = opts["maxsize"].cast<double>();
        p.percentile = opts["percentile"].cast<double>();
        p.topn = opts["topn"].cast<int>();
        p.preprocess = opts["preprocess"].cast<bool>();
        p.invert = opts["invert"].cast<bool>();
        p.refine =
            track::parse_refine(opts["refine"].cast<std::string>(), "granshock.track.locate: ");
        track::validate(p, "granshock.track.locate: ");
        std::vector<track::Feature> f;
        track::DetectStats st;
        {
          py::gil_scoped_release free;
          f = track::detect(img, p, &st);
        }
        py::dict d;
        auto col = [&](double track::Feature::*member) {
          py::array_t<double> a(static_cast<py::ssize_t>(f.size()));
          auto w = a.mutable_unchecked<1>();
          for (std::size_t k = 0; k < f.size(); ++k) w(static_cast<py::ssize_t>(k)) = f[k].*member;
          return a;
        };
        // trackpy's column order: y, x, mass, size, ecc, signal, raw_mass, ep
        d["y"] = col(&track::Feature::y);
        d["x"] = col(&track::Feature::x);
        d["mass"] = col(&track::Feature::mass);
        d["size"] = col(&track::Feature::size);
        d["ecc"] = col(&track::Feature::ecc);
        d["signal"] = col(&track::Feature::signal);
        d["raw_mass"] = col(&track::Feature::raw_mass);
        d["ep"] = col(&track::Feature::ep);
        d["width"] = col(&track::Feature::width);
        d["stats"] = py::dict(py::arg("background") = st.background, py::arg("noise") = st.noise,
                              py::arg("threshold") = st.threshold, py::arg("maxima") = st.maxima);
        return d;
      },
      py::arg("frame"), py::arg("options"),
      "features of one frame (the detection of `granshock track`) as a dict of columns; "
      "options: the [detect] keys");
  m.def(
      "link",
      [](const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& frames,
         double search_radius, double flow_cell, double first_radius, const std::string& strategy,
         int memory, const std::string& predictor) {
        if (!(search_radius > 0) || !std::isfinite(search_radius) || !(flow_cell > 0) ||
            !std::isfinite(flow_cell) || !(first_radius >= 0) || !std::isfinite(first_radius))
          throw ConfigError(fmt::format(
              "granshock.track.link: search_range and flow_cell must be finite and > 0, "
              "first_range finite and >= 0 (got {}, {}, {})",
              search_radius, flow_cell, first_radius));
        std::vector<std::vector<track::Feature>> feats(frames.size());
        for (std::size_t k = 0; k < frames.size(); ++k) {
          const auto& a = frames[k];
          if (a.ndim() != 2 || a.shape(1) != 2)
            throw ConfigError(
                fmt::format("granshock.track.link: frame {} must be an (n, 2) array of x, y", k));
          feats[k].resize(static_cast<std::size_t>(a.shape(0)));
          for (py::ssize_t i = 0; i < a.shape(0); ++i) {
            feats[k][static_cast<std::size_t>(i)].x = a.at(i, 0);
            feats[k][static_cast<std::size_t>(i)].y = a.at(i, 1);
            if (!std::isfinite(a.at(i, 0)) || !std::isfinite(a.at(i, 1)))
              throw ConfigError(fmt::format(
                  "granshock.track.link: feature {} of frame {} has a non-finite position", i, k));
          }
        }
        track::LinkParams p;
        p.search_radius = search_radius;
        p.flow_cell = flow_cell;
        p.first_radius = first_radius;
        p.strategy = track::parse_strategy(strategy, "granshock.track.link: strategy");
        if (memory < 0)
          throw ConfigError(fmt::format(
              "granshock.track.link: memory: expected whole frames >= 0, found {}", memory));
        p.memory = memory;
        if (predictor != "flow" && predictor != "none")
          throw ConfigError(fmt::format(
              "granshock.track.link: predictor: expected \"flow\" (granshock's: own step or "
              "local flow) or \"none\" (trackpy's default: where it was), found \"{}\" (trackpy's "
              "predictor objects are not taken)",
              predictor));
        p.predict = predictor == "flow";
        std::vector<std::vector<std::int64_t>> ids;
        {
          py::gil_scoped_release free;
          ids = track::link(feats, p);
        }
        return ids;
      },
      py::arg("frames"), py::arg("search_radius"), py::arg("flow_cell"), py::arg("first_radius"),
      py::arg("strategy") = "optimal", py::arg("memory") = 0, py::arg("predictor") = "flow",
      "track ids of every feature of every frame (the linker of `granshock track`)");
  m.def(
      "_finalize", [] { continuum::implicit_finalize(); },
      "release PETSc (called at interpreter exit)");
}
