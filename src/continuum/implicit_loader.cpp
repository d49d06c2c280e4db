// SPDX-License-Identifier: MIT
/// @file The implicit path's entry points (implicit.hpp) on this side of the plugin boundary:
/// the PETSc-free helpers, and the loader that opens libgranshock_implicit.so on the first
/// implicit solve (implicit_plugin.hpp says why and where it looks).
#include <dlfcn.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "continuum/implicit.hpp"
#include "continuum/implicit_plugin.hpp"
#include "core/error.hpp"
#include "granshock/version.hpp"

#ifndef GRANSHOCK_PLUGIN_BUILD_DIR
#define GRANSHOCK_PLUGIN_BUILD_DIR ""
#endif

namespace granshock::continuum {

namespace {

constexpr const char* kPluginName = "libgranshock_implicit.so";

const ImplicitPlugin* g_plugin = nullptr;  // set once, under g_once
std::once_flag g_once;
std::string g_load_error;

// The folder of the object (executable or shared module) this code was linked into.
std::filesystem::path own_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&own_dir), &info) == 0 || info.dli_fname == nullptr) return {};
  std::error_code ec;
  std::filesystem::path p = std::filesystem::canonical(info.dli_fname, ec);
  if (ec) p = info.dli_fname;
  return p.parent_path();
}

std::vector<std::filesystem::path> candidates() {
  std::vector<std::filesystem::path> c;
  // set, it is the only place looked at (a test, or a plugin kept apart from the build)
  if (const char* env = std::getenv("GRANSHOCK_PLUGIN_DIR"); env && *env) return {env};
  const std::filesystem::path self = own_dir();
  if (!self.empty()) {
    c.push_back(self);
    c.push_back(self / ".." / "lib" / "granshock");
    c.push_back(self / ".." / ".." / ".." / "granshock");
  }
  if (*GRANSHOCK_PLUGIN_BUILD_DIR) c.emplace_back(GRANSHOCK_PLUGIN_BUILD_DIR);
  return c;
}

// Check what the plugin answers against this build's layout; empty when they match.
std::string mismatch(const ImplicitPlugin& p) {
  const ImplicitPlugin want = implicit_plugin_layout();
  if (p.abi != want.abi)
    return fmt::format("plugin interface {} where this build has {}", p.abi, want.abi);
  if (p.options_size != want.options_size || p.status_size != want.status_size ||
      p.solver_size != want.solver_size || p.spec_size != want.spec_size)
    return "the solver's types have another layout there (a plugin of another build)";
  if (!p.solve_steady || !p.finalize || !p.world_ranks || !p.world_rank)
    return "an entry point is missing";
  if (std::string(p.git_describe ? p.git_describe : "") != kGitDescribe)
    return fmt::format("the plugin was built from {} and this program from {}",
                       p.git_describe ? p.git_describe : "?", kGitDescribe);
  return {};
}

void load() {
  std::string tried;
  for (const std::filesystem::path& dir : candidates()) {
    const std::filesystem::path file = dir / kPluginName;
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
      tried += fmt::format("\n  {} (not there)", file.lexically_normal().string());
      continue;
    }
    void* h = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = dlerror();
      tried += fmt::format("\n  {} (dlopen: {})", file.string(), e ? e : "unknown error");
      continue;
    }
    auto entry =
        reinterpret_cast<granshock_implicit_plugin_fn>(dlsym(h, "granshock_implicit_plugin"));
    if (!entry) {
      tried += fmt::format("\n  {} (no granshock_implicit_plugin symbol)", file.string());
      continue;
    }
    const ImplicitPlugin* p = entry();
    if (const std::string why = p ? mismatch(*p) : "no answer"; !why.empty()) {
      tried += fmt::format("\n  {} ({})", file.string(), why);
      continue;
    }
    g_plugin = p;  // never closed: PETSc registers atexit handlers inside it
    return;
  }
  g_load_error = fmt::format(
      "continuum (implicit): the PETSc plugin {} could not be loaded; looked at:{}\n"
      "Rebuild (make build), set GRANSHOCK_PLUGIN_DIR to the folder that holds it, or use "
      "continuum.solver = \"explicit\".",
      kPluginName, tried);
}

const ImplicitPlugin& plugin() {
  std::call_once(g_once, load);
  if (!g_plugin) throw IoError(g_load_error);  // an installation problem, not the physics
  return *g_plugin;
}

}  // namespace

ImplicitStatus solve_steady(Solver& s, const ImplicitOptions& opt) {
  return plugin().solve_steady(s, opt);
}

void implicit_finalize() {
  // only if a solve loaded it: a process that never solved implicitly never maps PETSc
  if (g_plugin) g_plugin->finalize();
}

int implicit_ranks(bool distributed) { return distributed ? plugin().world_ranks() : 1; }
int implicit_rank(bool distributed) { return distributed ? plugin().world_rank() : 0; }

int vars_of(const SolverSpec& spec) { return spec.plates.on ? kVars : 4; }

double residual_norm(Solver& s, const Cons& scale) {
  s.evaluate_rates(false);
  const int nq = vars_of(s.spec());
  double ss = 0;
  for (int j = 0; j < s.spec().ny; ++j)
    for (int i = 0; i < s.spec().nx; ++i) {
      if (s.solid(i, j)) continue;
      for (int q = 0; q < nq; ++q) ss += std::pow(s.rate(i, j)[q] / scale[q], 2);
    }
  return std::sqrt(ss / (static_cast<double>(s.spec().nx) * s.spec().ny));
}

}  // namespace granshock::continuum
