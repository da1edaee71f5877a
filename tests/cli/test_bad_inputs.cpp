#define BOOST_TEST_MODULE bad_inputs
// The bad-input regression suite (issue 18): every row of tests/cli/bad_inputs.txt is one command
// line of the hinfcon binary with what must come of it: the exit status, a fragment of its one-line
// message, the files that must not exist afterwards and those that must, an optional signal sent
// after a delay, and a limit on its wall time. Each row runs in a fresh directory; in every row,
// nothing named *.tmp* or *.old-* may be left anywhere in it. HINFCON_BAD_INPUT_TIME_SCALE (a
// factor, 1 when unset) stretches every wall-time limit: the sanitizer build sets it
// (tests/CMakeLists.txt), since AddressSanitizer slows the program down several times.
#include <glob.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Row {
  int line = 0;
  std::string name;
  int exit = 0;
  double seconds = 60.0;  // wall-time limit
  int signal = 0;         // sent after `after` s, 0: none
  double after = 0.0;
  std::string fragment, absent, present, setup, command;
};

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// "TERM@1.5" or "INT@1" or "-".
void parse_signal(const std::string& text, Row& r) {
  if (text == "-") return;
  const size_t at = text.find('@');
  BOOST_REQUIRE_MESSAGE(at != std::string::npos, "line " << r.line << ": signal " << text);
  const std::string name = text.substr(0, at);
  r.signal = name == "TERM" ? SIGTERM : name == "INT" ? SIGINT : 0;
  BOOST_REQUIRE_MESSAGE(r.signal != 0, "line " << r.line << ": unknown signal " << name);
  r.after = std::stod(text.substr(at + 1));
}

// The factor of HINFCON_BAD_INPUT_TIME_SCALE, 1 when unset.
double time_scale() {
  const char* text = std::getenv("HINFCON_BAD_INPUT_TIME_SCALE");
  if (!text || !*text) return 1.0;
  char* end = nullptr;
  const double f = std::strtod(text, &end);
  BOOST_REQUIRE_MESSAGE(*end == '\0' && f >= 1.0 && f <= 100.0,
                        "HINFCON_BAD_INPUT_TIME_SCALE: expected a factor in [1, 100], got " << text);
  return f;
}

// name | exit | seconds | signal | fragment | absent | present | setup | command (the rest).
std::vector<Row> read_rows(const fs::path& path) {
  std::ifstream in(path);
  BOOST_REQUIRE_MESSAGE(in, "cannot open " << path);
  std::vector<Row> rows;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (trim(text).empty() || trim(text)[0] == '#') continue;
    std::vector<std::string> f;
    size_t p = 0;
    for (int k = 0; k < 8; ++k) {
      const size_t q = text.find(" | ", p);
      BOOST_REQUIRE_MESSAGE(q != std::string::npos, path << ":" << line << ": expected 9 fields");
      f.push_back(trim(text.substr(p, q - p)));
      p = q + 3;
    }
    f.push_back(trim(text.substr(p)));
    Row r;
    r.line = line;
    r.name = f[0];
    r.exit = std::stoi(f[1]);
    r.seconds = std::stod(f[2]) * time_scale();
    parse_signal(f[3], r);
    r.fragment = f[4] == "-" ? "" : f[4];
    r.absent = f[5] == "-" ? "" : f[5];
    r.present = f[6] == "-" ? "" : f[6];
    r.setup = f[7] == "-" ? "" : f[7];
    r.command = f[8];
    rows.push_back(r);
  }
  return rows;
}

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, c))
    if (!trim(item).empty()) out.push_back(trim(item));
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shell command in `dir` with PATH leading to the hinfcon binary; stdout and stderr to files.
pid_t spawn(const std::string& command, const fs::path& dir) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (::chdir(dir.c_str()) != 0) ::_exit(127);
  const std::string path = std::string(HINFCON_BINARY_DIR) + ":" + std::getenv("PATH");
  ::setenv("PATH", path.c_str(), 1);
  ::setenv("HINFCON_SOURCE_DIR", HINFCON_SOURCE_DIR, 1);
  if (!std::freopen("stdout.log", "w", stdout) || !std::freopen("stderr.log", "w", stderr))
    ::_exit(127);
  ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
  ::_exit(127);
}

// Runs the row's command: its exit status (-signal when a signal ended it) and the time taken.
int run(const Row& r, const fs::path& dir, double& wall) {
  // exec: the signal reaches hinfcon itself, not the shell
  const pid_t pid = spawn("exec " + r.command, dir);
  BOOST_REQUIRE(pid > 0);
  const auto begin = Clock::now();
  bool sent = r.signal == 0;
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    wall = std::chrono::duration<double>(Clock::now() - begin).count();
    if (done == pid) break;
    if (!sent && wall >= r.after) {
      ::kill(pid, r.signal);
      sent = true;
    }
    if (wall > r.seconds + 5.0) {  // hung: stop it and fail the row
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -SIGKILL;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// PATTERN or PATTERN~TEXT: the files matching PATTERN (glob, in `dir`), and TEXT if given.
struct FileRule {
  std::vector<fs::path> matches;
  std::string text;
};
FileRule match(const std::string& rule, const fs::path& dir) {
  FileRule out;
  const size_t tilde = rule.find('~');
  const std::string pattern = (dir / rule.substr(0, tilde)).string();
  if (tilde != std::string::npos) out.text = rule.substr(tilde + 1);
  glob_t g{};
  if (::glob(pattern.c_str(), GLOB_PERIOD, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) out.matches.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  return out;
}

void check_files(const Row& r, const fs::path& dir) {
  for (const std::string& rule : split(r.absent, ',')) {
    const FileRule m = match(rule, dir);
    for (const fs::path& p : m.matches)
      BOOST_TEST((!m.text.empty() && slurp(p).find(m.text) == std::string::npos),
                 r.name << ": " << p.lexically_relative(dir).string() << " must not exist"
                        << (m.text.empty() ? "" : " with '" + m.text + "'"));
  }
  for (const std::string& rule : split(r.present, ',')) {
    const FileRule m = match(rule, dir);
    BOOST_TEST(!m.matches.empty(), r.name << ": " << rule << " must exist");
    for (const fs::path& p : m.matches)
      BOOST_TEST((m.text.empty() || slurp(p).find(m.text) != std::string::npos),
                 r.name << ": " << p.lexically_relative(dir).string() << " must hold '" << m.text
                        << "'");
  }
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    BOOST_TEST((name.find(".tmp") == std::string::npos && name.find(".old-") == std::string::npos),
               r.name << ": left behind: " << e.path().lexically_relative(dir).string());
  }
}

void check_row(const Row& r, const fs::path& root) {
  const fs::path dir = root / r.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  if (!r.setup.empty()) {
    const pid_t pid = spawn(r.setup, dir);
    int status = 0;
    ::waitpid(pid, &status, 0);
    BOOST_REQUIRE_MESSAGE(WIFEXITED(status) && WEXITSTATUS(status) == 0,
                          r.name << ": setup failed: " << r.setup << "\n"
                                 << slurp(dir / "stderr.log"));
  }
  double wall = 0.0;
  const int got = run(r, dir, wall);
  const std::string err = slurp(dir / "stderr.log");
  fs::remove(dir / "stdout.log");
  fs::remove(dir / "stderr.log");
  BOOST_TEST(got == r.exit, r.name << " (line " << r.line << "): exit " << got << ", expected "
                                   << r.exit << "; stderr: " << err);
  BOOST_TEST_MESSAGE(r.name << ": exit " << got << " in " << wall << " s");
  BOOST_TEST(wall <= r.seconds, r.name << ": took " << wall << " s, limit " << r.seconds << " s");
  if (!r.fragment.empty())
    BOOST_TEST(err.find(r.fragment) != std::string::npos,
               r.name << ": stderr lacks '" << r.fragment << "': " << err);
  if (r.exit == 2 || r.exit == 3) {  // an error is one line
    BOOST_TEST((!err.empty() && err.find('\n') == err.size() - 1),
               r.name << ": expected one line on stderr, got: " << err);
  }
  check_files(r, dir);
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_row_of_the_table) {
  const fs::path binary = fs::path(HINFCON_BINARY_DIR) / "hinfcon";
  BOOST_REQUIRE_MESSAGE(fs::exists(binary), binary << " is missing: build the hinfcon target");
  const std::vector<Row> rows =
      read_rows(fs::path(HINFCON_SOURCE_DIR) / "tests" / "cli" / "bad_inputs.txt");
  BOOST_REQUIRE(!rows.empty());
  const fs::path root = fs::path(HINFCON_BINARY_DIR) / "test-bad-inputs";
  const char* only = std::getenv("HINFCON_BAD_INPUT_ROW");  // run one row by name
  if (only && !*only) only = nullptr;                       // set but empty: every row
  // A name that is no row's would run nothing and pass: refused (a typo, a renamed row).
  BOOST_REQUIRE_MESSAGE(!only || std::any_of(rows.begin(), rows.end(),
                                             [&](const Row& r) { return r.name == only; }),
                        "HINFCON_BAD_INPUT_ROW=" << only
                                                 << ": no row of bad_inputs.txt has that name");
  for (const Row& r : rows) {
    if (only && r.name != only) continue;
    BOOST_TEST_CONTEXT(r.name << ": " << r.command) { check_row(r, root); }
  }
}
