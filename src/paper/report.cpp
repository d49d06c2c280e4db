// SPDX-License-Identifier: MIT
#include "paper/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

#include "core/io.hpp"
#include "granshock/version.hpp"

namespace granshock::wedge {

namespace fs = std::filesystem;

namespace {

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    for (int s : {18, 12, 6, 0}) out += t[(v >> s) & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s)
    o += c == '<'   ? "&lt;"
         : c == '>' ? "&gt;"
         : c == '&' ? "&amp;"
         : c == '"' ? "&quot;"
                    : std::string(1, c);
  return o;
}

// The figures of `granshock paper`, in the paper's order, with their captions.
const std::vector<std::pair<std::string, std::string>>& figure_table() {
  static const std::vector<std::pair<std::string, std::string>> t{
      {"fig1_snapshot.png",
       "Fig. 1 (the paper's snapshot): the particles of the MD with wall friction around the tip "
       "(68 x 45 sigma) at the end of the run, with their velocities as arrows coloured by speed."},
      {"fig2_ux.png",
       "Fig. 2: the horizontal velocity u_x with streamlines in the paper's 130 x 104 sigma "
       "window, for the MD with and without wall friction, the continuum, the elastic gas and "
       "e = 0.90; the dashed line is the cut of Fig. 4; each MD panel gives its largest |u_x|, "
       "the e = 0.90 panel also the paper's 27 % below the e = 0.97 run's."},
      {"fig3_fan.png",
       "Fig. 3: the expansion fans at the wedge's base corners: u_x with streamlines, MD with wall "
       "friction (white: too few particles; a colour bar with arrows is clipped)."},
      {"fig4_profiles.png",
       "Fig. 4: u_x, volume fraction and T along the cut y = -40 sigma, the runs of Fig. 2 "
       "overlaid (bands: +-2 block standard errors where a run has them)."},
      {"fig_methods_cut.png",
       "Beyond the paper: the frictionless case by three methods along y = -40 sigma: MD, DSMC of "
       "the Enskog-Boltzmann equation, and the continuum with wall reading A and with the "
       "kinetic-theory wedge wall."},
      {"maps.png",
       "Beyond the paper: the Mach number, T (log scale) and volume fraction of the MD with wall "
       "friction over the whole cell."},
      {"fig_free_fall.png",
       "The free-stream acceleration: the free stream's mean u_y squared against height for the MD "
       "with and without plate friction; solid: each run's fit, dotted: the paper's g_eff (8.9 and "
       "9.8 m/s^2) through the same points."},
      {"mach_freestream.png",
       "The free-stream Mach number from the inlet to the tip (MD with wall friction) at several "
       "distances from the axis; the paper's Mach 7 at entry and 12 at the tip are drawn; below, "
       "the same bins' sound speed against the paper's typical 0.09 m/s."},
      {"regime_map.png",
       "Beyond the paper (full mode): where the continuum holds: the theory-matched MD against "
       "the continuum over Mach number, volume fraction and e."}};
  return t;
}

}  // namespace

std::vector<std::string> in_paper_order(std::vector<std::string> figures) {
  const auto& t = figure_table();
  auto rank = [&](const std::string& p) {
    const std::string name = fs::path(p).filename().string();
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k].first == name) return k;
    return t.size();
  };
  std::stable_sort(figures.begin(), figures.end(),
                   [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return figures;
}

std::string figure_caption(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  for (const auto& [file, caption] : figure_table())
    if (file == name) return caption;
  return "";
}

nlohmann::ordered_json claims_json(const std::vector<Claim>& claims) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& c : claims)
    rows.push_back({{"id", c.id},
                    {"quantity", c.quantity},
                    {"paper", c.paper},
                    {"granshock", c.granshock},
                    {"difference", c.difference},
                    {"tolerance", c.tolerance},
                    {"verdict", c.verdict},
                    {"paper_value", c.paper_value},
                    {"granshock_value", c.granshock_value},
                    {"reference_value", c.reference_value},
                    {"definition", c.definition},
                    {"paper_source", c.source}});
  return rows;
}

void write_report(const fs::path& out, const Report& r) {
  int agree = 0;
  for (const auto& c : r.claims) agree += c.verdict == "agrees";
  const std::vector<std::string> figs = in_paper_order(r.figures);
  const char* columns_note =
      "*difference*: granshock minus the paper's value, in the paper's unit (— where the paper "
      "states a bound or a yes/no claim: the granshock column then holds the measured value); "
      "*tolerance*: what \"agrees\" means for the row.";

  std::string md = fmt::format(
      "# Shocks in Supersonic Sand, reproduced by granshock\n\n"
      "Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002). granshock {} ({}), `granshock "
      "paper{}`, {:.0f} s wall time. **{} of {} claims agree.**\n\n{}\n\n"
      "| quantity | paper | granshock | difference | tolerance | verdict |\n"
      "|---|---|---|---|---|---|\n",
      kVersion, kGitDescribe, r.quick ? " --quick" : "", r.wall_seconds, agree, r.claims.size(),
      columns_note);
  for (const auto& c : r.claims)
    md += fmt::format("| {} | {} | {} | {} | {} | **{}** |\n", c.quantity, c.paper, c.granshock,
                      c.difference, c.tolerance, c.verdict);
  md += "\n## How each row is measured\n\n";
  for (const auto& c : r.claims)
    md +=
        fmt::format("- **{}** (`{}`): {} *Source:* {}\n", c.quantity, c.id, c.definition, c.source);
  md += "\n## Parameters the paper does not state, and the defaults used\n\n";
  for (const auto& d : r.defaults) md += "- " + d + "\n";
  md +=
      "\nSweeps of the uncertain parameters (wall friction, beta0, wedge half-angle) are in "
      "docs/paper.md. No parameter was tuned to make a row agree.\n\n## Runs\n\n"
      "| run | config | wall time [s] |\n|---|---|---|\n";
  for (const auto& run : r.runs)
    md += fmt::format("| {} | `{}` | {:.1f} |\n", run["name"].get<std::string>(),
                      run["config"].get<std::string>(), run["wall_seconds"].get<double>());
  if (!figs.empty()) {
    md += "\n## Figures\n\n";
    for (const auto& f : figs) {
      const std::string cap = figure_caption(f);
      md += fmt::format("![{}]({})\n\n{}\n\n", cap.empty() ? f : cap, f, cap);
    }
  }
  write_text_atomic(out / "report.md", md);

  std::string html =
      "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>granshock paper</title><style>"
      "body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse}"
      "td,th{border:1px solid #999;padding:4px 8px;vertical-align:top}.agrees{background:#d8f5d0}"
      ".disagrees{background:#f8d0d0}.not_measured{background:#eee}img{max-width:100%}"
      "figcaption{font-size:90%;margin-bottom:2em}</style></head><body>";
  html += fmt::format(
      "<h1>Shocks in Supersonic Sand, reproduced by granshock</h1><p>Rericha, Bizon, Shattuck "
      "&amp; Swinney, PRL 88, 014302 (2002). granshock {} ({}), mode {}, {:.0f} s wall time. "
      "<b>{} of {} claims agree.</b></p><p>{}</p><table><tr><th>quantity</th><th>paper</th>"
      "<th>granshock</th><th>difference</th><th>tolerance</th><th>verdict</th></tr>",
      kVersion, kGitDescribe, r.quick ? "--quick" : "full", r.wall_seconds, agree, r.claims.size(),
      html_escape(columns_note));
  for (const auto& c : r.claims)
    html += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td><b>{}</b></td>"
        "</tr>",
        c.verdict, html_escape(c.quantity), html_escape(c.paper), html_escape(c.granshock),
        html_escape(c.difference), html_escape(c.tolerance), c.verdict);
  html += "</table><h2>How each row is measured</h2><ul>";
  for (const auto& c : r.claims)
    html += "<li><b>" + html_escape(c.quantity) + "</b>: " + html_escape(c.definition) +
            " <i>Source:</i> " + html_escape(c.source) + "</li>";
  html += "</ul><h2>Parameters the paper does not state</h2><ul>";
  for (const auto& d : r.defaults) html += "<li>" + html_escape(d) + "</li>";
  html += "</ul><h2>Figures</h2>";
  for (const auto& f : figs) {
    const std::string cap = figure_caption(f);
    html += "<figure><img alt=\"" + html_escape(cap.empty() ? f : cap) +
            "\" src=\"data:image/png;base64," + base64(read_text(out / f)) + "\"><figcaption>" +
            html_escape(cap.empty() ? f : cap) + "</figcaption></figure>";
  }
  html += "</body></html>\n";
  write_text_atomic(out / "report.html", html);
}

}  // namespace granshock::wedge
