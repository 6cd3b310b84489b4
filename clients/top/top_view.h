#pragma once

// How sgad-top shows a snapshot: a full-screen view (a policy table and a simulator table
// with columns fitted to the terminal's width and rows to its height), plain lines (one
// per process, for a pipe or a log), and JSON lines. Every text that came off the network
// is sanitized before it is shown (printable ASCII only). All functions are thread-safe
// (no shared state).

#include <string>
#include <vector>

#include "clients/top/top_model.h"
#include "common/json/json.h"

namespace sgad {

/// `text` with every byte outside printable ASCII replaced by '?', cut to `max_chars`
/// (the last kept character then becomes '~').
std::string SanitizeText(const std::string& text, size_t max_chars);

/// The screen's lines for a terminal of `columns` x `rows` characters (at least 20 x 5
/// are used whatever is given): a title, the policy table, the simulator table and the
/// monitor's counters. No line is longer than `columns`; there are at most `rows` lines.
/// Columns that do not fit are left out, least important first; rows that do not fit are
/// summarized in one line ("... 12 more simulators"). `help` is shown in the title.
std::vector<std::string> RenderScreen(const TopSnapshot& snapshot, int columns, int rows,
                                      const std::string& help = "q: quit");

/// `lines` as one full-screen frame of ANSI escapes: cursor home, every line cleared to
/// its end, the rest of the screen cleared. The last line is not followed by a newline,
/// so the screen never scrolls.
std::string ScreenFrame(const std::vector<std::string>& lines);

/// One JSON object per process: policies first ("kind":"policy"), then simulators
/// ("kind":"simulator"). Unknown values are null.
std::vector<Json> SnapshotJson(const TopSnapshot& snapshot);

/// One plain line per process, the JSON fields as key=value after the kind and id, e.g.
/// "policy policy0 state=ok age_s=0.4 clients=2 ...".
std::vector<std::string> PlainLines(const TopSnapshot& snapshot);

/// One compact JSON line per process (SnapshotJson, each as JsonLine).
std::vector<std::string> JsonLines(const TopSnapshot& snapshot);

}  // namespace sgad
