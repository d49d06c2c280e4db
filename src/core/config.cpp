// SPDX-License-Identifier: MIT
#include "core/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cctype>
#include <regex>

#include "core/error.hpp"

namespace granshock {
namespace {

std::string describe(const toml::node* n) {
  if (!n) return "nothing";
  std::ostringstream os;
  switch (n->type()) {
    case toml::node_type::string:
      os << "string \"" << n->as_string()->get() << "\"";
      break;
    case toml::node_type::integer:
      os << "integer " << *n->as_integer();
      break;
    case toml::node_type::floating_point:
      os << "float " << *n->as_floating_point();
      break;
    case toml::node_type::boolean:
      os << "boolean " << (**n->as_boolean() ? "true" : "false");
      break;
    case toml::node_type::array:
      os << "array of " << n->as_array()->size();
      break;
    case toml::node_type::table:
      os << "table";
      break;
    case toml::node_type::date:
      os << "date " << *n->as_date();
      break;
    case toml::node_type::time:
      os << "time of day " << *n->as_time();
      break;
    case toml::node_type::date_time:
      os << "date-time " << *n->as_date_time();
      break;
    default:
      os << "value";
      break;
  }
  return os.str();
}

std::string fmt_num(double v) { return fmt::format("{:g}", v); }

void apply_override(toml::table& root, const std::string& ov, const std::string& source) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(fmt::format("--set '{}': expected section.key=value", ov));
  const std::string key = ov.substr(0, eq);
  const std::string value = ov.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& p : parts)
    if (p.empty()) throw ConfigError(fmt::format("--set '{}': empty key component", ov));
  toml::table* t = &root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    toml::node* n = t->get(parts[k]);
    if (!n) {
      t->insert(parts[k], toml::table{});
      n = t->get(parts[k]);
    }
    if (!n->is_table())
      throw ConfigError(fmt::format("--set '{}': '{}' in {} is not a table", ov, parts[k], source));
    t = n->as_table();
  }
  toml::table tmp;
  try {
    tmp = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    tmp = toml::table{};
    tmp.insert("v", value);  // bare word: a string
  }
  t->insert_or_assign(parts.back(), std::move(*tmp.get("v")));
}

}  // namespace

Config Config::parse(std::string_view text, const std::string& source_name,
                     const std::vector<std::string>& overrides) {
  Config c;
  c.source_ = source_name;
  c.provenance_ = source_name;
  // an effective config read back (a resume) keeps the source it was first made from (a
  // regression: the provenance named DIR/config.effective.toml after a resume)
  {
    const std::string_view tag = "\n# Source: ";
    const auto at = text.find(tag);
    if (text.rfind("# Effective configuration", 0) == 0 && at != std::string_view::npos) {
      const auto end = text.find('\n', at + tag.size());
      c.provenance_ = std::string(text.substr(
          at + tag.size(), end == std::string_view::npos ? end : end - at - tag.size()));
    }
  }
  try {
    *c.src_ = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", source_name,
                                  e.source().begin.line, e.source().begin.column, e.description()));
  }
  for (const auto& ov : overrides) {
    apply_override(*c.src_, ov, source_name);
    c.overridden_.insert(ov.substr(0, ov.find('=')));
  }
  return c;
}

Config Config::load(const std::string& path, const std::vector<std::string>& overrides) {
  toml::table t;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))  // an ifstream opens a directory and reads nothing
    throw IoError(fmt::format("config file '{}': is a directory, expected a TOML file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("config file '{}': cannot be opened", path));
  // a config is a few kB: read at most 16 MB (`md /dev/zero` read forever), in 64 kB pieces (a
  // zero-filled 16 MB buffer was the largest allocation of a 10^5-particle MD run)
  constexpr std::size_t kMax = 16u << 20, kChunk = 64u << 10;
  std::string text;
  while (in && text.size() <= kMax) {
    const std::size_t at = text.size();
    text.resize(at + kChunk);
    in.read(text.data() + at, static_cast<std::streamsize>(kChunk));
    text.resize(at + static_cast<std::size_t>(in.gcount()));
  }
  if (text.size() > kMax)
    throw IoError(fmt::format("config file '{}': more than 16 MB, not a config", path));
  return parse(text, path, overrides);
}

Section Config::section(std::string_view name) {
  used_.insert(std::string(name));
  const toml::table* s = nullptr;
  if (const toml::node* n = src_->get(name)) {
    if (!n->is_table())
      throw ConfigError(
          fmt::format("{}: '{}' must be a table [{}], found {}", source_, name, name, describe(n)));
    s = n->as_table();
  }
  if (!eff_->get(name)) eff_->insert(name, toml::table{});
  return Section(this, s, eff_->get(name)->as_table(), std::string(name));
}

std::vector<Section> Config::table_array(std::string_view name) {
  used_.insert(std::string(name));
  std::vector<Section> out;
  const toml::node* n = src_->get(name);
  if (!n) return out;
  const toml::array* arr = n->as_array();
  if (!arr || !arr->is_array_of_tables())
    throw ConfigError(fmt::format("{}: '{}' must be an array of tables [[{}]], found {}", source_,
                                  name, name, describe(n)));
  eff_->insert_or_assign(name, toml::array{});
  toml::array* earr = eff_->get(name)->as_array();
  for (std::size_t i = 0; i < arr->size(); ++i) earr->push_back(toml::table{});
  for (std::size_t i = 0; i < arr->size(); ++i) {
    out.push_back(Section(this, arr->get(i)->as_table(), earr->get(i)->as_table(),
                          fmt::format("{}[{}]", name, i)));
  }
  return out;
}

void Config::check_unknown() const {
  std::vector<std::string> unknown;
  auto walk = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
    for (const auto& [k, v] : t) {
      const std::string p =
          prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (!used_.count(p)) {
        unknown.push_back(p);
        continue;
      }
      if (const auto* sub = v.as_table()) self(self, *sub, p);
      if (const auto* arr = v.as_array(); arr && arr->is_array_of_tables()) {
        for (std::size_t i = 0; i < arr->size(); ++i)
          self(self, *arr->get(i)->as_table(), fmt::format("{}[{}]", p, i));
      }
    }
  };
  walk(walk, *src_, "");
  if (unknown.empty()) return;
  // one line per unknown key: where it came from, the nearest known key, the keys of its table
  auto table_of = [](const std::string& key) {
    const auto dot = key.rfind('.');
    return dot == std::string::npos ? std::string() : key.substr(0, dot);
  };
  std::string text;
  for (const auto& u : unknown) {
    std::string best;
    std::size_t best_d = 4;  // at most 3 edits away
    std::string siblings;
    for (const auto& k : used_) {
      const std::size_t dk = edit_distance(u, k);
      if (dk < best_d) best_d = dk, best = k;
      if (table_of(k) == table_of(u))
        siblings += (siblings.empty() ? "" : ", ") +
                    k.substr(table_of(k).empty() ? 0 : table_of(k).size() + 1);
    }
    bool from_set = false;  // the key itself, or a table that only a --set key created
    for (const auto& o : overridden_) from_set = from_set || o == u || o.rfind(u + ".", 0) == 0;
    text += fmt::format("{}unknown config key '{}'{}{}", text.empty() ? "" : "; ", u,
                        from_set ? " (from --set)" : fmt::format(" (in {})", source_),
                        best.empty() ? "" : fmt::format(", did you mean '{}'?", best));
    if (!siblings.empty() && best.empty())
      text += fmt::format(" [{}] takes: {}", table_of(u), siblings);
  }
  throw ConfigError(text + " (docs/config.md lists every key)");
}

namespace {
// toml++ writes floats with 17 significant digits (gap = 1.6000000000000001); rewrite each
// float outside strings in the shortest form that reads back to the same double (fmt's "{}"),
// keeping a decimal point so that it stays a TOML float.
std::string shortest_floats(const std::string& text) {
  static const std::regex number(
      R"([-+]?[0-9]+\.[0-9]+(?:[eE][-+]?[0-9]+)?|[-+]?[0-9]+[eE][-+]?[0-9]+)");
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '"' || text[i] == '\'') {  // copy a string literal as it is
      const char q = text[i];
      std::size_t j = i + 1;
      while (j < text.size() && text[j] != q && text[j] != '\n')
        j += (text[j] == '\\' && q == '"') ? 2 : 1;
      out.append(text, i, std::min(j + 1, text.size()) - i);
      i = j + 1;
      continue;
    }
    if (text[i] == '#') {  // a comment, to the end of the line
      const std::size_t j = text.find('\n', i);
      out.append(text, i, (j == std::string::npos ? text.size() : j) - i);
      i = j == std::string::npos ? text.size() : j;
      continue;
    }
    std::smatch m;
    const bool start = i == 0 || !(std::isalnum(static_cast<unsigned char>(text[i - 1])) ||
                                   text[i - 1] == '_' || text[i - 1] == '.');
    if (start &&
        (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '-' || text[i] == '+') &&
        std::regex_search(text.begin() + static_cast<std::ptrdiff_t>(i), text.end(), m, number,
                          std::regex_constants::match_continuous)) {
      const std::string tok = m.str();
      std::string f = fmt::format("{}", std::stod(tok));
      if (f.find_first_of(".eEn") == std::string::npos) f += ".0";  // 2 -> 2.0 (n: inf, nan)
      out += f;
      i += tok.size();
      continue;
    }
    out += text[i++];
  }
  return out;
}
}  // namespace

std::string Config::effective_toml() const {
  std::ostringstream os;
  os << "# Effective configuration: every key the run used, defaults included.\n";
  os << "# Source: " << provenance_ << "\n";
  os << "# Units of each key: see docs/config.md\n";
  std::ostringstream body;
  body << toml::toml_formatter(*eff_) << "\n";
  os << shortest_floats(body.str());
  return os.str();
}

std::size_t edit_distance(std::string_view a, std::string_view b) {  // Levenshtein
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

// ---------------------------------------------------------------- Section

std::string Section::path(std::string_view key) const { return prefix_ + "." + std::string(key); }

void Section::fail(std::string_view key, std::string_view expected, std::string_view found) const {
  throw ConfigError(fmt::format("{}: config key '{}': expected {}, found {}", cfg_->source_,
                                path(key), expected, found));
}

bool Section::has(std::string_view key) const { return src_ && src_->get(key); }

const toml::node* Section::lookup(std::string_view key) {
  cfg_->used_.insert(path(key));
  return src_ ? src_->get(key) : nullptr;
}

void Section::record(std::string_view key, toml::node&& value, std::string_view unit) {
  eff_->insert_or_assign(key, std::move(value));
  if (!unit.empty()) cfg_->units_[path(key)] = std::string(unit);
}

static constexpr double kInf = std::numeric_limits<double>::infinity();

static std::string range_text(double min, double max, std::string_view unit, bool finite = false) {
  const std::string u = unit.empty() ? "" : fmt::format(" [{}]", unit);
  // "finite" is said where a bound is open (a closed range [min, max] is finite already)
  const char* a = finite && (std::isinf(min) || std::isinf(max)) ? "a finite number" : "a number";
  if (std::isinf(min) && std::isinf(max)) return a + u;
  if (std::isinf(max)) return fmt::format("{} >= {}{}", a, fmt_num(min), u);
  if (std::isinf(min)) return fmt::format("{} <= {}{}", a, fmt_num(max), u);
  return fmt::format("{} in [{}, {}]{}", a, fmt_num(min), fmt_num(max), u);
}

static bool as_number(const toml::node* n, double& out) {
  if (auto v = n->as_floating_point()) {
    out = v->get();
    return true;
  }
  if (auto v = n->as_integer()) {
    out = static_cast<double>(v->get());
    return true;
  }
  return false;
}

double Section::get_double(std::string_view key, double def, std::string_view unit, double min,
                           double max) {
  const toml::node* n = lookup(key);
  double v = def;
  if (n && !as_number(n, v)) fail(key, range_text(min, max, unit, true), describe(n));
  // Every number is finite where it enters: an infinite length, mass or temperature has no
  // meaning here, and one that passed would surface later as a NaN far from its key.
  if (!std::isfinite(v) || v < min || v > max)
    fail(key, range_text(min, max, unit, true), fmt_num(v));
  record(key, toml::value<double>(v), unit);
  return v;
}

double Section::get_limit(std::string_view key, double def, std::string_view unit, double min) {
  const toml::node* n = lookup(key);
  double v = def;
  const std::string expected = range_text(min, kInf, unit) + ", or inf for no limit";
  if (n && !as_number(n, v)) fail(key, expected, describe(n));
  if (std::isnan(v) || v < min) fail(key, expected, fmt_num(v));
  record(key, toml::value<double>(v), unit);
  return v;
}

double Section::require_double(std::string_view key, std::string_view unit, double min,
                               double max) {
  if (!src_ || !src_->get(key)) fail(key, range_text(min, max, unit) + " (required)", "nothing");
  return get_double(key, 0.0, unit, min, max);
}

std::int64_t Section::get_int(std::string_view key, std::int64_t def, std::int64_t min,
                              std::int64_t max) {
  const toml::node* n = lookup(key);
  std::int64_t v = def;
  const std::string expected = fmt::format("an integer in [{}, {}]", min, max);
  if (n) {
    if (auto iv = n->as_integer())
      v = iv->get();
    else if (auto fv = n->as_floating_point();
             fv && std::floor(fv->get()) == fv->get() && std::abs(fv->get()) < 9e15)
      v = static_cast<std::int64_t>(fv->get());
    else
      fail(key, expected, describe(n));
  }
  if (v < min || v > max) fail(key, expected, std::to_string(v));
  record(key, toml::value<std::int64_t>(v), "");
  return v;
}

bool Section::get_bool(std::string_view key, bool def) {
  const toml::node* n = lookup(key);
  bool v = def;
  if (n) {
    if (auto b = n->as_boolean())
      v = b->get();
    else
      fail(key, "true or false", describe(n));
  }
  record(key, toml::value<bool>(v), "");
  return v;
}

std::string Section::get_string(std::string_view key, std::string_view def) {
  const toml::node* n = lookup(key);
  std::string v(def);
  if (n) {
    if (auto s = n->as_string())
      v = s->get();
    else
      fail(key, "a string", describe(n));
  }
  record(key, toml::value<std::string>(v), "");
  return v;
}

std::string Section::get_choice(std::string_view key, std::string_view def,
                                const std::vector<std::string>& choices) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "\"" : " | \"") + c + "\"";
  const toml::node* n = lookup(key);
  std::string v(def);
  if (n) {
    if (auto s = n->as_string())
      v = s->get();
    else
      fail(key, "one of " + list, describe(n));
  }
  bool ok = false;
  for (const auto& c : choices) ok = ok || c == v;
  if (!ok) fail(key, "one of " + list, "\"" + v + "\"");
  record(key, toml::value<std::string>(v), "");
  return v;
}

Vec3 Section::get_vec3(std::string_view key, Vec3 def, std::string_view unit) {
  const toml::node* n = lookup(key);
  Vec3 v = def;
  const std::string expected =
      fmt::format("an array of 3 finite numbers{}", unit.empty() ? "" : fmt::format(" [{}]", unit));
  if (n) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(key, expected, describe(n));
    for (int k = 0; k < 3; ++k) {
      double x;
      if (!as_number(a->get(k), x) || !std::isfinite(x)) fail(key, expected, describe(a->get(k)));
      v[k] = x;
    }
  }
  record(key, toml::array{v.x, v.y, v.z}, unit);
  return v;
}

std::vector<bool> Section::get_bool3(std::string_view key, std::vector<bool> def) {
  const toml::node* n = lookup(key);
  std::vector<bool> v = def;
  if (n) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(key, "an array of 3 booleans", describe(n));
    for (int k = 0; k < 3; ++k) {
      auto b = a->get(k)->as_boolean();
      if (!b) fail(key, "an array of 3 booleans", describe(a->get(k)));
      v[k] = b->get();
    }
  }
  record(key, toml::array{bool(v[0]), bool(v[1]), bool(v[2])}, "");
  return v;
}

std::vector<Vec3> Section::get_vec3_list(std::string_view key, std::string_view unit) {
  const toml::node* n = lookup(key);
  std::vector<Vec3> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  const std::string expected = "an array of [x, y, z] arrays of finite numbers";
  if (!a) fail(key, expected, describe(n));
  toml::array rec;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::array* e = a->get(i)->as_array();
    if (!e || e->size() != 3)
      fail(key, expected, fmt::format("entry {}: {}", i, describe(a->get(i))));
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      if (!as_number(e->get(k), v[k]) || !std::isfinite(v[k]))
        fail(key, expected, describe(e->get(k)));
    out.push_back(v);
    rec.push_back(toml::array{v.x, v.y, v.z});
  }
  record(key, std::move(rec), unit);
  return out;
}

namespace {
void flatten(const toml::table& t, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  for (const auto& [k, node] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) {
      flatten(*sub, key, out);
    } else if (const auto* arr = node.as_array(); arr && arr->is_array_of_tables()) {
      for (std::size_t n = 0; n < arr->size(); ++n)
        flatten(*arr->get(n)->as_table(), key + "." + std::to_string(n), out);
    } else {
      std::ostringstream ss;
      node.visit([&](const auto& v) {
        if constexpr (toml::is_floating_point<decltype(v)>)
          ss << fmt::format("{}", v.get());  // shortest form
        else
          ss << v;
      });
      out[key] = ss.str();
    }
  }
}

std::map<std::string, std::string> flat_toml(const std::string& text, const char* which) {
  std::map<std::string, std::string> m;
  try {
    flatten(toml::parse(text), "", m);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("the {} config is not valid TOML: {}", which, e.description()));
  }
  return m;
}
}  // namespace

std::vector<ConfigChange> config_changes(const std::string& before_toml,
                                         const std::string& after_toml) {
  const auto a = flat_toml(before_toml, "checkpointed"), b = flat_toml(after_toml, "current");
  std::vector<ConfigChange> out;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end())
      out.push_back({k, v, "(absent)"});
    else if (it->second != v)
      out.push_back({k, v, it->second});
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) out.push_back({k, "(absent)", v});
  std::sort(out.begin(), out.end(),
            [](const ConfigChange& x, const ConfigChange& y) { return x.key < y.key; });
  return out;
}

std::vector<ConfigChange> check_resume_config(const std::string& checkpoint_toml,
                                              const std::string& now_toml,
                                              const std::vector<std::string>& safe,
                                              const std::string& what) {
  auto is_safe = [&](const std::string& key) {
    for (const auto& s : safe) {
      if (s == key) return true;
      if (s.size() > 2 && s.ends_with(".*") && key.rfind(s.substr(0, s.size() - 1), 0) == 0)
        return true;
    }
    return false;
  };
  std::vector<ConfigChange> ok;
  std::string refused;
  for (const auto& c : config_changes(checkpoint_toml, now_toml)) {
    if (is_safe(c.key)) {
      ok.push_back(c);
    } else {
      refused += fmt::format("{}{} = {} in the checkpoint, {} now", refused.empty() ? "" : "; ",
                             c.key, c.before, c.after);
    }
  }
  if (!refused.empty()) {
    std::string allowed;
    for (const auto& s : safe) allowed += (allowed.empty() ? "" : ", ") + s;
    throw ConfigError(fmt::format(
        "--resume refused: {} was written with another physics or sampling ({}). A resume "
        "may change only {}; start a new run for the rest",
        what, refused, allowed.empty() ? "nothing" : allowed));
  }
  return ok;
}

}  // namespace granshock
