// `packwave study`: the paper's study end to end (issue 5).
//
// Every sample (procedure, seed) is run by this same program in a child
// process: `packwave prepare ... --resume`, then `packwave compress ...
// --resume` (which computes the moduli of every state), one core each, up to
// `study.parallel` at a time. Children write atomically and checkpoint, so an
// interrupted study run again with the same --output continues where it
// stopped and does not redo finished samples; one failed sample does not stop
// the others. The tables (table.csv, summary.csv) are then gathered from the
// samples' path tables, and the figures and the report are made by the
// embedded matplotlib script (study_report.py, run with /usr/bin/python3).
//
// Layout of DIR:
//   study.toml                  the effective configuration (children read it)
//   <P>/s<seed>/prepare/        state.pwstate, summary.json (packwave prepare)
//   <P>/s<seed>/path/           path.csv, one state per pressure (packwave compress)
//   <P>/s<seed>/{prepare,path}.log
//   table.csv, summary.csv, lab_data.csv, figures/*.png|svg, report.md, report.html
#include "packwave/study.hpp"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "packwave/embedded.hpp"
#include "packwave/table.hpp"

extern char** environ;

namespace packwave::cli {

namespace fs = std::filesystem;

namespace {

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", std::localtime(&t));
  return buf;
}

struct Sample {
  std::string procedure;
  long seed = 0;
  fs::path dir;
  enum class Stage { Prepare, Path, Done, Failed } stage = Stage::Prepare;
  std::string failure;
};

/// A finished preparation: summary.json says equilibrium true.
bool prepared(const fs::path& dir) {
  const fs::path summary = dir / "prepare" / "summary.json";
  if (!fs::exists(summary) || !fs::exists(dir / "prepare" / "state.pwstate")) return false;
  return read_file(summary).find("\"equilibrium\": true") != std::string::npos;
}

/// A finished path: every point in path.csv, all in equilibrium.
bool path_done(const fs::path& dir, size_t points) {
  const fs::path table = dir / "path" / "path.csv";
  if (!fs::exists(table)) return false;
  const CsvTable t = CsvTable::parse(read_file(table), table.string());
  if (t.rows.size() != points) return false;
  const size_t eq = t.column("equilibrium");
  return std::all_of(t.rows.begin(), t.rows.end(), [&](const auto& r) { return r[eq] == "true"; });
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError(fmt::format("cannot start {}: {}", args[0], std::strerror(rc)));
  return pid;
}

std::string join_pressures(const std::vector<double>& p) {
  std::string s;
  for (size_t k = 0; k < p.size(); ++k) s += fmt::format("{}{:.9g}", k ? "," : "", p[k]);
  return s;
}

/// Rough cost, from the steps measured at N = 4000 (docs/results.md) and a
/// throughput of 5e6 particle-steps per second per core [core-seconds].
double expected_core_seconds(const Config& cfg) {
  const std::map<std::string, double> steps{{"A", 2.0e6}, {"B", 4.0e5}, {"C", 5.5e5}, {"D", 1.6e5}};
  const double n = static_cast<double>(cfg.preparation.grains);
  const double path_steps = 1.5e4 * static_cast<double>(cfg.study.pressures.size()) * (cfg.study.cycle ? 2 : 1);
  double total = 0.0;
  bool a_counted = false;
  for (const auto& p : cfg.study.procedures) {
    total += steps.at(p) + path_steps;
    if (p == "A") a_counted = true;
  }
  if (!a_counted && std::find(cfg.study.procedures.begin(), cfg.study.procedures.end(), "C") != cfg.study.procedures.end())
    total += steps.at("A");
  return total * n * static_cast<double>(cfg.study.samples) / 5e6;
}

/// Validate and merge the overlay files (columns source,sample,pressure,V_P,V_S).
std::string merged_lab_data(const std::vector<std::string>& files) {
  std::string out = "source,sample,pressure,V_P,V_S\n";
  for (const auto& f : files) {
    if (!fs::exists(f)) throw InputError(fmt::format("study.lab_data: {}: no such file", f));
    std::string text = read_file(f);
    // Lines starting with '#' are comments (the citation of the data).
    std::string body;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
      if (line.empty() || line[0] != '#') body += line + "\n";
    const CsvTable t = CsvTable::parse(body, f);
    const std::vector<std::string> want{"source", "sample", "pressure", "V_P", "V_S"};
    if (t.header != want)
      throw InputError(fmt::format("{}: expected the columns source,sample,pressure,V_P,V_S (pressure in Pa, "
                                   "velocities in m/s), got {}",
                                   f, fmt::join(t.header, ",")));
    for (size_t r = 0; r < t.rows.size(); ++r) {
      for (size_t c = 2; c < 5; ++c) {
        const std::string& v = t.rows[r][c];
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        // V_S may be empty (longitudinal data only).
        if (c == 4 && v.empty()) continue;
        if (v.empty() || *end != '\0' || !std::isfinite(x) || !(x > 0.0))
          throw InputError(fmt::format("{}: data row {}: column {} expects a positive number, got '{}'", f, r + 1,
                                       want[c], v));
      }
      out += fmt::format("{}\n", fmt::join(t.rows[r], ","));
    }
  }
  return out;
}

const std::vector<std::string> kSummaryColumns{"phi",    "z",       "z_star",  "x0",    "sliding_fraction",
                                               "B",      "G",       "V_P",     "V_S",   "rho",
                                               "B_voigt", "G_voigt", "B_emt", "G_emt", "pressure"};

/// table.csv: every sample's path rows, prefixed by procedure and seed.
CsvTable gather_table(const std::vector<Sample>& samples, const fs::path& out) {
  CsvTable all;
  for (const Sample& s : samples) {
    const fs::path table = s.dir / "path" / "path.csv";
    if (!fs::exists(table)) continue;
    const CsvTable t = CsvTable::parse(read_file(table), table.string());
    if (all.header.empty()) {
      all.header = {"procedure", "seed"};
      all.header.insert(all.header.end(), t.header.begin(), t.header.end());
    }
    const size_t state = t.column("state");
    for (auto row : t.rows) {
      row[state] = (fs::relative(s.dir, out) / "path" / row[state]).string();
      row.insert(row.begin(), {s.procedure, std::to_string(s.seed)});
      all.rows.push_back(row);
    }
  }
  return all;
}

/// summary.csv: mean and sample standard deviation over the samples of each
/// procedure, point of the path (index) and branch; equilibrium rows only,
/// moduli columns from rows whose moduli are ok.
CsvTable summarise(const CsvTable& table) {
  CsvTable sum;
  sum.header = {"procedure", "index", "branch", "target_pressure", "samples"};
  for (const auto& c : kSummaryColumns) {
    sum.header.push_back(c + "_mean");
    sum.header.push_back(c + "_std");
  }
  if (table.rows.empty()) return sum;
  const size_t proc = table.column("procedure"), idx = table.column("index"), br = table.column("branch"),
               target = table.column("target_pressure"), eq = table.column("equilibrium"),
               status = table.column("moduli_status");
  std::map<std::tuple<std::string, int, std::string>, std::vector<const std::vector<std::string>*>> groups;
  for (const auto& r : table.rows)
    if (r[eq] == "true") groups[{r[proc], std::stoi(r[idx]), r[br]}].push_back(&r);
  for (const auto& [key, rows] : groups) {
    std::vector<std::string> line{std::get<0>(key), std::to_string(std::get<1>(key)), std::get<2>(key),
                                  (*rows.front())[target], std::to_string(rows.size())};
    for (const auto& c : kSummaryColumns) {
      const size_t col = table.column(c);
      static const std::vector<std::string> moduli{"B", "G", "V_P", "V_S", "rho", "B_voigt", "G_voigt", "B_emt", "G_emt"};
      const bool modulus = std::find(moduli.begin(), moduli.end(), c) != moduli.end();
      std::vector<double> v;
      for (const auto* r : rows)
        if (!modulus || (*r)[status] == "ok") v.push_back(std::strtod((*r)[col].c_str(), nullptr));
      double mean = 0.0, var = 0.0;
      for (double x : v) mean += x;
      if (!v.empty()) mean /= double(v.size());
      for (double x : v) var += (x - mean) * (x - mean);
      const double sd = v.size() > 1 ? std::sqrt(var / double(v.size() - 1)) : 0.0;
      line.push_back(v.empty() ? "" : fmt::format("{:.9g}", mean));
      line.push_back(v.empty() ? "" : fmt::format("{:.9g}", sd));
    }
    sum.rows.push_back(line);
  }
  return sum;
}

}  // namespace

int cmd_study(const std::string& file, const std::string& output, int parallel_override, bool report_only,
              bool json) {
  Config cfg = file.empty() ? parse_config(embedded_quick_study(), "examples/quick.toml (embedded)")
                            : load_config(file);
  // Overlay files are relative to the study file.
  const fs::path base = file.empty() ? fs::current_path() : fs::absolute(file).parent_path();
  for (auto& f : cfg.study.lab_data)
    if (fs::path(f).is_relative()) f = (base / f).lexically_normal().string();
  const std::vector<double>& pressures = cfg.study.pressures;
  if (!std::is_sorted(pressures.begin(), pressures.end()) ||
      std::adjacent_find(pressures.begin(), pressures.end()) != pressures.end())
    throw InputError(fmt::format("{}: study.pressures must increase strictly", file.empty() ? "(embedded)" : file));
  const std::string lab = merged_lab_data(cfg.study.lab_data);  // bad overlays fail before any run

  const fs::path out = fs::absolute(output);
  fs::create_directories(out);
  const fs::path config_copy = out / "study.toml";
  const std::string effective = config_toml(cfg);
  if (fs::exists(config_copy) && read_file(config_copy) != effective)
    throw InputError(fmt::format("{}: this directory holds a study with another configuration; use another "
                                 "--output or the same study file",
                                 config_copy.string()));
  write_file_atomically(config_copy, effective);
  write_file_atomically(out / "lab_data.csv", lab);
  // How many samples run at once does not change the study.
  if (parallel_override > 0) cfg.study.parallel = parallel_override;

  // Samples: A first (C waits for the A state of its seed), then D, B, C.
  std::vector<std::string> procs;
  const auto wants = [&](const char* p) {
    return std::find(cfg.study.procedures.begin(), cfg.study.procedures.end(), p) != cfg.study.procedures.end();
  };
  for (const char* p : {"A", "D", "B", "C"})
    if (wants(p) || (std::string(p) == "A" && wants("C"))) procs.push_back(p);
  // Seed by seed, so that an interrupted study has whole seeds finished.
  std::vector<Sample> samples;
  for (long k = 0; k < cfg.study.samples; ++k)
    for (const auto& p : procs) {
      Sample s;
      s.procedure = p;
      s.seed = cfg.study.first_seed + k;
      s.dir = out / p / fmt::format("s{}", s.seed);
      samples.push_back(s);
    }
  const size_t points = pressures.size() * (cfg.study.cycle ? 2 : 1) - (cfg.study.cycle ? 1 : 0);
  const int workers = cfg.study.parallel > 0 ? static_cast<int>(cfg.study.parallel)
                                             : std::max(1u, std::thread::hardware_concurrency());
  const double cost = expected_core_seconds(cfg);
  fmt::print("study: procedures {}, {} sample(s) each, {} grains, {} pressures{} -> {}\n",
             fmt::join(cfg.study.procedures, ","), cfg.study.samples, cfg.preparation.grains, pressures.size(),
             cfg.study.cycle ? " and back" : "", out.string());
  fmt::print("study: expected cost about {:.2g} core-hours, {:.2g} h on {} worker(s) (rough: steps measured at "
             "N = 4000, 5e6 particle-steps/s per core)\n",
             cost / 3600.0, cost / 3600.0 / workers, workers);
  std::fflush(stdout);

  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::map<pid_t, Sample*> running;
  const auto start = std::chrono::steady_clock::now();
  auto find_a = [&](long seed) -> Sample* {
    for (auto& s : samples)
      if (s.procedure == "A" && s.seed == seed) return &s;
    return nullptr;
  };
  // Advance a sample past the stages finished on disk; true when it is done.
  // (An A sample run only for the C of its seed needs no path.)
  auto refresh = [&](Sample& s) {
    if (s.stage == Sample::Stage::Prepare && prepared(s.dir))
      s.stage = wants(s.procedure.c_str()) ? Sample::Stage::Path : Sample::Stage::Done;
    if (s.stage == Sample::Stage::Path && path_done(s.dir, points)) s.stage = Sample::Stage::Done;
    return s.stage == Sample::Stage::Done;
  };
  auto next_ready = [&]() -> Sample* {
    for (auto& s : samples) {
      if (s.stage == Sample::Stage::Done || s.stage == Sample::Stage::Failed) continue;
      bool busy = false;
      for (const auto& [pid, r] : running) busy |= r == &s;
      if (busy) continue;
      // Look again on disk: another study working on the same directory (two
      // runners share the samples through the directory locks) may have
      // finished this stage meanwhile.
      if (refresh(s)) continue;
      if (s.procedure == "C" && s.stage == Sample::Stage::Prepare) {
        Sample* a = find_a(s.seed);
        if (a->stage == Sample::Stage::Failed) {
          s.stage = Sample::Stage::Failed;
          s.failure = "its A state could not be prepared";
          continue;
        }
        if (!prepared(a->dir)) continue;
      }
      return &s;
    }
    return nullptr;
  };
  // Skip what is finished already.
  for (auto& s : samples)
    if (refresh(s) && wants(s.procedure.c_str()))
      fmt::print("[{}] {} s{}: finished before, kept\n", now_text(), s.procedure, s.seed);
  for (;;) {
    while (!report_only && static_cast<int>(running.size()) < workers) {
      Sample* s = next_ready();
      if (!s) break;
      fs::create_directories(s->dir);
      std::vector<std::string> args{self};
      fs::path log;
      if (s->stage == Sample::Stage::Prepare) {
        args.insert(args.end(), {"prepare", "--protocol", s->procedure, "--seed", std::to_string(s->seed),
                                 "--output", (s->dir / "prepare").string(), "--config", config_copy.string(),
                                 "--threads", "1", "--resume"});
        if (s->procedure == "C")
          args.insert(args.end(), {"--from", (find_a(s->seed)->dir / "prepare" / "state.pwstate").string()});
        log = s->dir / "prepare.log";
      } else {
        args.insert(args.end(), {"compress", (s->dir / "prepare" / "state.pwstate").string(), "--pressures",
                                 join_pressures(pressures), "--output", (s->dir / "path").string(), "--config",
                                 config_copy.string(), "--threads", "1", "--resume"});
        if (cfg.study.cycle) args.push_back("--cycle");
        log = s->dir / "path.log";
      }
      running[spawn(args, log)] = s;
      fmt::print("[{}] {} s{}: {} started (log {})\n", now_text(), s->procedure, s->seed,
                 s->stage == Sample::Stage::Prepare ? "preparation" : "compression path", log.string());
      std::fflush(stdout);
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw IoError(fmt::format("waitpid: {}", std::strerror(errno)));
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Sample* s = it->second;
    running.erase(it);
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (s->stage == Sample::Stage::Prepare) {
      if (rc == 0 && prepared(s->dir)) {
        // An A sample run only for the C of its seed needs no path.
        s->stage = wants(s->procedure.c_str()) ? Sample::Stage::Path : Sample::Stage::Done;
        fmt::print("[{}] {} s{}: prepared ({:.0f} s into the study)\n", now_text(), s->procedure, s->seed, t);
      } else {
        s->stage = Sample::Stage::Failed;
        s->failure = rc == 3 ? fmt::format("its directory is in use by another packwave process, or could not be "
                                           "written (see {})",
                                           (s->dir / "prepare.log").string())
                             : fmt::format("preparation exited with {} (see {})", rc, (s->dir / "prepare.log").string());
      }
    } else {
      if (rc == 0 && path_done(s->dir, points)) {
        s->stage = Sample::Stage::Done;
        fmt::print("[{}] {} s{}: compression path done ({:.0f} s into the study)\n", now_text(), s->procedure,
                   s->seed, t);
      } else {
        s->stage = Sample::Stage::Failed;
        s->failure = fmt::format("compression path exited with {} (see {})", rc, (s->dir / "path.log").string());
      }
    }
    if (s->stage == Sample::Stage::Failed)
      fmt::print("[{}] {} s{}: FAILED: {}\n", now_text(), s->procedure, s->seed, s->failure);
    std::fflush(stdout);
  }

  // Tables, figures, report. Samples of A run only for C are not reported.
  std::vector<Sample> reported;
  for (const auto& s : samples)
    if (wants(s.procedure.c_str())) reported.push_back(s);
  const CsvTable table = gather_table(reported, out);
  write_file_atomically(out / "table.csv", table.str());
  write_file_atomically(out / "summary.csv", summarise(table).str());
  std::string failures = "procedure,seed,reason\n";
  int failed = 0;
  for (const auto& s : samples)
    if (s.stage != Sample::Stage::Done) {
      ++failed;
      failures += fmt::format("{},{},{}\n", s.procedure, s.seed,
                              s.stage == Sample::Stage::Failed ? s.failure : "not run (--report-only)");
    }
  write_file_atomically(out / "failures.csv", failures);
  write_file_atomically(out / "study_report.py", embedded_report_script());
  const std::string python = "/usr/bin/python3";
  int plot_rc = 127;
  if (fs::exists(python)) {
    const pid_t pid = spawn({python, (out / "study_report.py").string(), out.string()}, out / "report.log");
    int status = 0;
    waitpid(pid, &status, 0);
    plot_rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (json) {
    fmt::print("{{\n  \"output\": \"{}\",\n  \"samples\": {},\n  \"failed\": {},\n  \"report\": {},\n  \"wall_seconds\": {:.1f}\n}}\n",
               out.string(), samples.size(), failed, plot_rc == 0 ? "true" : "false", wall);
  } else {
    fmt::print("study: {} sample(s), {} not finished; {:.0f} s\n", samples.size(), failed, wall);
    fmt::print("wrote {}, {}{}\n", (out / "table.csv").string(), (out / "summary.csv").string(),
               plot_rc == 0 ? fmt::format(", {} and the figures in {}", (out / "report.md").string(),
                                          (out / "figures").string())
                            : "");
  }
  if (plot_rc != 0)
    std::fprintf(stderr, "packwave: the figures and the report could not be made (%s; see %s): install "
                 "python3-matplotlib (scripts/bootstrap.sh does)\n",
                 plot_rc == 127 ? "no /usr/bin/python3" : "the report script failed", (out / "report.log").c_str());
  return failed > 0 || plot_rc != 0 ? 1 : 0;
}

}  // namespace packwave::cli
