#include "clients/top/top_view.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <numeric>

#include <fmt/format.h>

namespace sgad {
namespace {

/// Longest id shown in a table cell, characters.
constexpr size_t kMaxIdChars = 24;
/// Separator between table columns.
constexpr const char* kGap = "  ";

/// One column of a table: its header, right-aligned or not, and how important it is
/// (0 is kept first). A flexible column takes the width left over and is cut to it.
struct Column {
  std::string header;
  bool right = false;
  int priority = 0;
  bool flex = false;
};

/// A table: columns and rows of cells (already sanitized text).
struct Table {
  std::vector<Column> columns;
  std::vector<std::vector<std::string>> rows;
};

std::string Cut(const std::string& s, size_t width) {
  if (s.size() <= width) return s;
  if (width == 0) return {};
  return s.substr(0, width - 1) + "~";
}

/// The header and row lines of `table` in `width` characters.
std::vector<std::string> Layout(const Table& table, int width) {
  const size_t n = table.columns.size();
  std::vector<size_t> natural(n);
  for (size_t c = 0; c < n; ++c) {
    natural[c] = table.columns[c].header.size();
    for (const auto& row : table.rows) natural[c] = std::max(natural[c], row[c].size());
  }
  // Keep columns by priority (stable: leftmost first among equals) while they fit.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return table.columns[a].priority < table.columns[b].priority;
  });
  std::vector<bool> keep(n, false);
  std::vector<size_t> widths = natural;
  size_t used = 0;
  size_t kept = 0;
  for (size_t c : order) {
    const size_t need = (kept > 0 ? 2 : 0) +
                        (table.columns[c].flex ? table.columns[c].header.size() : natural[c]);
    if (used + need > static_cast<size_t>(width)) continue;
    keep[c] = true;
    used += need;
    ++kept;
    if (table.columns[c].flex) widths[c] = table.columns[c].header.size();
  }
  // A kept flexible column grows into what is left, up to its natural width.
  for (size_t c = 0; c < n; ++c) {
    if (keep[c] && table.columns[c].flex) {
      const size_t room = static_cast<size_t>(width) - used;
      const size_t grow = std::min(room, natural[c] - widths[c]);
      widths[c] += grow;
      used += grow;
    }
  }
  auto line = [&](auto cell_of) {
    std::string out;
    bool first = true;
    for (size_t c = 0; c < n; ++c) {
      if (!keep[c]) continue;
      if (!first) out += kGap;
      first = false;
      const std::string text = Cut(cell_of(c), widths[c]);
      const std::string pad(widths[c] - text.size(), ' ');
      out += table.columns[c].right ? pad + text : text + pad;
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
  };
  std::vector<std::string> lines;
  lines.push_back(line([&](size_t c) { return table.columns[c].header; }));
  for (const auto& row : table.rows) lines.push_back(line([&](size_t c) { return row[c]; }));
  return lines;
}

std::string Fixed(double v, int decimals) {
  if (v < 0 || !std::isfinite(v)) return "-";
  return fmt::format("{:.{}f}", v, decimals);
}

std::string Int(int64_t v) { return v < 0 ? "-" : std::to_string(v); }

/// A duration in its largest units: 42s, 3m07s, 5h02m, 2d03h.
std::string Duration(double s) {
  if (s < 0 || !std::isfinite(s)) return "-";
  const auto t = static_cast<int64_t>(s);
  if (t < 60) return fmt::format("{}s", t);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  if (t < 86400) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  return fmt::format("{}d{:02}h", t / 86400, (t % 86400) / 3600);
}

/// The nonzero counters as "name=n name=n", or "-".
std::string NonZero(const std::vector<NamedCount>& counts, const std::string& prefix = {}) {
  std::string out;
  for (const auto& [name, n] : counts) {
    if (n == 0) continue;
    if (!out.empty()) out += ' ';
    out += fmt::format("{}{}={}", prefix, name, n);
  }
  return out;
}

Table PolicyTable(const std::vector<PolicyRow>& rows) {
  Table t;
  t.columns = {{"POLICY", false, 0},     {"STATE", false, 0},   {"CLI", true, 1},
               {"CHUNK/S", true, 0},     {"P50MS", true, 1},    {"P99MS", true, 1},
               {"QUEUE", true, 2},       {"BATCH 50/90/MAX", true, 2}, {"BATCH/S", true, 3},
               {"SAMPLER", false, 3},    {"UP", true, 4},       {"AUTH", false, 4},
               {"ERRORS", false, 5, true}};
  for (const PolicyRow& p : rows) {
    std::string errors = NonZero(p.rejections);
    const std::string auth = NonZero(p.auth_rejections, "auth.");
    if (!auth.empty()) errors += (errors.empty() ? "" : " ") + auth;
    if (p.missed_heartbeats > 0) {
      errors += fmt::format("{}missed_heartbeats={}", errors.empty() ? "" : " ", p.missed_heartbeats);
    }
    t.rows.push_back({SanitizeText(p.id, kMaxIdChars),
                      p.stale ? fmt::format("STALE {}", Duration(p.age_s)) : "ok",
                      Int(p.client_count),
                      Fixed(p.chunk_rate, 1),
                      Fixed(p.latency_p50_ms, 2),
                      Fixed(p.latency_p99_ms, 2),
                      Int(p.queue_depth),
                      p.batch_max > 0 ? fmt::format("{}/{}/{}", p.batch_p50, p.batch_p90, p.batch_max) : "-",
                      Fixed(p.batch_rate, 1),
                      p.sampler.empty() ? "-" : SanitizeText(p.sampler, 16),
                      Duration(p.uptime_s),
                      p.authenticated ? "on" : "off",
                      errors.empty() ? "-" : errors});
  }
  return t;
}

Table SimTable(const std::vector<SimRow>& rows) {
  Table t;
  t.columns = {{"SIM", false, 0},   {"STATE", false, 0},  {"EP", true, 0},     {"STEP", true, 0},
               {"HELD", true, 1},   {"LATE", true, 1},    {"D", true, 1},      {"DMAX", true, 2},
               {"RTT MS", true, 2}, {"CHUNKS", true, 3},  {"H", true, 3},      {"CLOCK", false, 3},
               {"TASK", false, 4},  {"SAMPLER", false, 4}, {"LAST", false, 4}, {"EPS", true, 5},
               {"SEED", true, 6}};
  for (const SimRow& s : rows) {
    t.rows.push_back({SanitizeText(s.id, kMaxIdChars),
                      s.stale ? fmt::format("STALE {}", Duration(s.age_s)) : s.state,
                      Int(s.episode),
                      Int(s.step),
                      Int(s.held),
                      Int(s.late),
                      Int(s.delay),
                      Int(s.delay_max),
                      Fixed(s.rtt_ms, 2),
                      Int(s.chunks),
                      s.action_horizon > 0 ? Int(s.action_horizon) : "-",
                      s.clock.empty() ? "-" : SanitizeText(s.clock, 10),
                      s.task.empty() ? "-" : SanitizeText(s.task, 16),
                      s.sampler.empty() ? "-" : SanitizeText(s.sampler, 16),
                      s.score < 0 ? "-" : fmt::format("{:.3f} {}", s.score, s.success ? "ok" : "fail"),
                      Int(s.episodes_ended),
                      s.episode < 0 ? "-" : std::to_string(s.seed)});
  }
  return t;
}

std::string ClockTime(int64_t utime) {
  const std::time_t t = static_cast<std::time_t>(utime / 1000000);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buffer[16];
  std::strftime(buffer, sizeof(buffer), "%H:%M:%S", &tm);
  return buffer;
}

Json OrNull(double v, int decimals) {
  return v < 0 || !std::isfinite(v) ? Json() : JsonNumber(RoundTo(v, decimals));
}
Json OrNull(int64_t v) { return v < 0 ? Json() : Json(v); }

}  // namespace

std::string SanitizeText(const std::string& text, size_t max_chars) {
  std::string out;
  out.reserve(std::min(text.size(), max_chars));
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    out += (c >= 0x20 && c < 0x7f) ? ch : '?';
    if (out.size() > max_chars) break;
  }
  return Cut(out, max_chars);
}

std::vector<std::string> RenderScreen(const TopSnapshot& s, int columns, int rows,
                                      const std::string& help) {
  columns = std::max(columns, 20);
  rows = std::max(rows, 5);
  std::vector<std::string> policy_lines = Layout(PolicyTable(s.policies), columns);
  std::vector<std::string> sim_lines = Layout(SimTable(s.simulators), columns);

  std::vector<std::string> footer;
  footer.push_back(fmt::format(
      "heard {} messages: {} decode errors, {} handler errors, {} dropped by auth; tracking {}/{} "
      "policies, {}/{} simulators",
      s.received, s.decode_errors, s.handler_errors, s.auth_dropped, s.policies.size(),
      s.max_policies, s.simulators.size(), s.max_simulators));
  if (s.untracked_policy_messages > 0 || s.untracked_sim_messages > 0) {
    footer.push_back(fmt::format(
        "TABLES FULL (max_policies {}, max_simulators {}): {} heartbeats and {} simulator "
        "messages of untracked processes ignored",
        s.max_policies, s.max_simulators, s.untracked_policy_messages, s.untracked_sim_messages));
  }
  if (!s.others.empty()) {
    std::string also = "also heard:";
    for (const ProcessRow& p : s.others) {
      also += fmt::format(" {}:{} ({})", SanitizeText(p.process, kMaxIdChars),
                          SanitizeText(p.instance, 40), Duration(p.age_s));
    }
    footer.push_back(also);
  }

  std::vector<std::string> lines;
  std::string title = fmt::format("sgad-top  {}  {}  auth {}  {}", SanitizeText(s.url, 60),
                                  ClockTime(s.utime), s.authenticated ? "on" : "off", help);
  while (!title.empty() && title.back() == ' ') title.pop_back();
  lines.push_back(std::move(title));
  // Rows left for table bodies: title, two table titles, two headers, one blank line.
  const int fixed = 6 + static_cast<int>(footer.size());
  const int body = std::max(0, rows - fixed);
  const int np = static_cast<int>(policy_lines.size()) - 1;
  const int ns = static_cast<int>(sim_lines.size()) - 1;
  int show_p = np, show_s = ns;
  if (np + ns > body) {
    // Both tables get rows; a table cut short spends one of its rows on "... N more".
    show_p = std::min(np, std::max(1, body / 3));
    show_s = std::max(0, body - show_p);
    if (show_s > ns) {
      show_p = std::min(np, body - ns);
      show_s = ns;
    }
  }
  auto add_table = [&](const std::string& title, const std::vector<std::string>& table,
                       int total, int shown, const char* noun) {
    lines.push_back(Cut(fmt::format("{} ({})", title, total), static_cast<size_t>(columns)));
    lines.push_back(table[0]);
    if (shown >= total) {
      for (int i = 0; i < total; ++i) lines.push_back(table[static_cast<size_t>(i) + 1]);
      return;
    }
    for (int i = 0; i + 1 < shown; ++i) lines.push_back(table[static_cast<size_t>(i) + 1]);
    if (shown > 0) {
      lines.push_back(Cut(fmt::format("... {} more {} (enlarge the terminal)",
                                      total - std::max(0, shown - 1), noun),
                          static_cast<size_t>(columns)));
    }
  };
  add_table("POLICIES", policy_lines, np, show_p, "policies");
  lines.emplace_back();
  add_table("SIMULATORS", sim_lines, ns, show_s, "simulators");
  for (const std::string& f : footer) lines.push_back(Cut(f, static_cast<size_t>(columns)));
  for (std::string& l : lines) l = Cut(l, static_cast<size_t>(columns));
  if (lines.size() > static_cast<size_t>(rows)) lines.resize(static_cast<size_t>(rows));
  return lines;
}

std::string ScreenFrame(const std::vector<std::string>& lines) {
  std::string out = "\x1b[H";
  for (size_t i = 0; i < lines.size(); ++i) {
    out += lines[i];
    out += "\x1b[K";
    if (i + 1 < lines.size()) out += "\r\n";
  }
  out += "\x1b[J";
  return out;
}

std::vector<Json> SnapshotJson(const TopSnapshot& s) {
  std::vector<Json> out;
  for (const PolicyRow& p : s.policies) {
    Json j;
    j["kind"] = "policy";
    j["id"] = p.id;
    j["state"] = p.stale ? "stale" : "ok";
    j["age_s"] = JsonNumber(RoundTo(p.age_s, 1));
    j["uptime_s"] = JsonNumber(RoundTo(p.uptime_s, 1));
    j["clients"] = p.client_count;
    j["client_ids"] = p.clients;
    j["chunks_served"] = p.chunks_served;
    j["chunk_rate"] = OrNull(p.chunk_rate, 1);
    j["latency_p50_ms"] = JsonNumber(RoundTo(p.latency_p50_ms, 3));
    j["latency_p99_ms"] = JsonNumber(RoundTo(p.latency_p99_ms, 3));
    j["queue_depth"] = p.queue_depth;
    j["batches"] = p.batches;
    j["batch_rate"] = OrNull(p.batch_rate, 1);
    j["batch_p50"] = p.batch_p50;
    j["batch_p90"] = p.batch_p90;
    j["batch_max"] = p.batch_max;
    j["sampler"] = p.sampler.empty() ? Json() : Json(p.sampler);
    for (const auto& [name, n] : p.rejections) j[name] = n;
    j["authenticated"] = p.authenticated;
    for (const auto& [name, n] : p.auth_rejections) j["auth_" + name] = n;
    j["heartbeats"] = p.heartbeats;
    j["missed_heartbeats"] = p.missed_heartbeats;
    out.push_back(std::move(j));
  }
  for (const SimRow& r : s.simulators) {
    Json j;
    j["kind"] = "simulator";
    j["id"] = r.id;
    j["state"] = r.state;
    j["age_s"] = JsonNumber(RoundTo(r.age_s, 1));
    j["task"] = r.task.empty() ? Json() : Json(r.task);
    j["clock"] = r.clock.empty() ? Json() : Json(r.clock);
    j["sampler"] = r.sampler.empty() ? Json() : Json(r.sampler);
    j["episode"] = OrNull(r.episode);
    j["seed"] = r.seed;
    j["step"] = r.step;
    j["action_horizon"] = r.action_horizon;
    j["held_steps"] = r.held;
    j["late_chunks"] = r.late;
    j["chunks"] = r.chunks;
    j["delay"] = OrNull(r.delay);
    j["delay_max"] = OrNull(r.delay_max);
    j["rtt_ms"] = OrNull(r.rtt_ms, 3);
    j["ended"] = r.ended;
    j["last_score"] = r.score < 0 ? Json() : JsonNumber(r.score);
    j["last_success"] = r.score < 0 ? Json() : Json(r.success);
    j["episodes_ended"] = r.episodes_ended;
    out.push_back(std::move(j));
  }
  return out;
}

std::vector<std::string> PlainLines(const TopSnapshot& s) {
  std::vector<std::string> lines;
  for (const Json& j : SnapshotJson(s)) {
    std::string id = SanitizeText(j["id"].get<std::string>(), 256);
    std::replace(id.begin(), id.end(), ' ', '_');
    std::string line = j["kind"].get<std::string>() + " " + id;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "kind" || it.key() == "id") continue;
      std::string value;
      if (it->is_string()) {
        value = SanitizeText(it->get<std::string>(), 256);
      } else if (it->is_array()) {
        for (const Json& e : *it) {
          if (!value.empty()) value += ',';
          value += e.is_string() ? SanitizeText(e.get<std::string>(), 256) : JsonLine(e);
        }
        if (value.empty()) value = "-";
      } else if (it->is_null()) {
        value = "-";
      } else {
        value = JsonLine(*it);
      }
      std::replace(value.begin(), value.end(), ' ', '_');
      line += " " + it.key() + "=" + value;
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

std::vector<std::string> JsonLines(const TopSnapshot& s) {
  std::vector<std::string> lines;
  for (const Json& j : SnapshotJson(s)) lines.push_back(JsonLine(j));
  return lines;
}

}  // namespace sgad
