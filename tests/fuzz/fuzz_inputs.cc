// fuzz_inputs: feeds the real `colonsim` binary cut and mutated copies of
// every file it reads (meshes as PLY ASCII and binary, STL and OBJ, centreline
// and landmarks CSV, a policy checkpoint, a YAML config, an eval's trajectory
// CSV and summary.json) and checks that each run ends within the time limit
// with exit 0, or exit 1 and an error naming one of its files; never a
// signal, a hang, an internal error or a sanitizer report. The time limit is
// on CPU time (see Run).
//
//   fuzz_inputs --colonsim BIN --work DIR [--long] [--seed N] [--timeout-s T]
//               [--kinds ply,stl,...]
//
// The seed files are small (a 500-triangle tube colon, a 5-step eval) so a
// case costs one process start and a load (0.2-0.5 s). The default run is
// CI-sized (about 130 cases, 30 s); --long takes about 60 times as many
// cases, with every cut of the first 400 bytes and checkpoints whose header
// is mutated behind a valid CRC. Every failing case's input is kept
// in DIR/failures/ with the command that failed. Exit 0: all cases passed.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "colonsim/nn/checkpoint.h"

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string colonsim;
  fs::path work;
  bool long_run = false;
  uint64_t seed = 1;
  double timeout_s = 2.0;
  std::vector<std::string> kinds;  // empty: all
};

std::string ReadBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void WriteBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << bytes;
  if (!f) {
    std::fprintf(stderr, "fuzz_inputs: cannot write %s (is --work writable?)\n", p.c_str());
    std::exit(2);
  }
}

// ------------------------------ seed files ---------------------------------

// a closed tube along a gentle arc, 300 mm long and 22 mm in radius (above
// the insufflation threshold, so loading it is intake only)
struct Tube {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<float, 3>> centerline;
};

Tube MakeTube() {
  constexpr int kRings = 21, kAround = 12;
  constexpr double kLength = 300, kRadius = 22, kBend = 40;  // mm; sideways sag of the arc
  Tube t;
  auto axis = [&](double s) {  // point of the axis at arc fraction s
    return std::array<double, 3>{kBend * std::sin(M_PI * s), 0.0, kLength * s};
  };
  for (int r = 0; r < kRings; ++r) {
    const auto c = axis(double(r) / (kRings - 1));
    for (int k = 0; k < kAround; ++k) {
      const double a = 2 * M_PI * k / kAround;
      t.vertices.push_back({float(c[0] + kRadius * std::cos(a)), float(c[1] + kRadius * std::sin(a)), float(c[2])});
    }
  }
  for (int r = 0; r + 1 < kRings; ++r)
    for (int k = 0; k < kAround; ++k) {
      const int a = r * kAround + k, b = r * kAround + (k + 1) % kAround;
      t.triangles.push_back({a, b, b + kAround});
      t.triangles.push_back({a, b + kAround, a + kAround});
    }
  // caps: a fan to a centre vertex at each end, facing out
  const int first = static_cast<int>(t.vertices.size());
  const auto c0 = axis(0), c1 = axis(1);
  t.vertices.push_back({float(c0[0]), float(c0[1]), float(c0[2])});
  t.vertices.push_back({float(c1[0]), float(c1[1]), float(c1[2])});
  const int last_ring = (kRings - 1) * kAround;
  for (int k = 0; k < kAround; ++k) {
    const int n = (k + 1) % kAround;
    t.triangles.push_back({first, n, k});
    t.triangles.push_back({first + 1, last_ring + k, last_ring + n});
  }
  for (int i = 0; i <= 29; ++i) {
    const auto c = axis((5 + 10.0 * i) / kLength);
    t.centerline.push_back({float(c[0]), float(c[1]), float(c[2])});
  }
  return t;
}

std::string PlyAscii(const Tube& t) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment fuzz seed tube, units mm\nelement vertex " << t.vertices.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << t.triangles.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : t.vertices) s << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
  for (const auto& f : t.triangles) s << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  return s.str();
}

template <typename V>
void Put(std::string* out, V v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string PlyBinary(const Tube& t) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\nelement vertex " << t.vertices.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << t.triangles.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string s = h.str();
  for (const auto& v : t.vertices)
    for (float x : v) Put(&s, x);
  for (const auto& f : t.triangles) {
    Put<uint8_t>(&s, 3);
    for (int i : f) Put<int32_t>(&s, i);
  }
  return s;
}

std::string StlBinary(const Tube& t) {
  std::string s(80, ' ');
  s.replace(0, 14, "fuzz seed tube");
  Put<uint32_t>(&s, static_cast<uint32_t>(t.triangles.size()));
  for (const auto& f : t.triangles) {
    for (int k = 0; k < 3; ++k) Put<float>(&s, 0.f);  // normal: readers recompute it
    for (int i : f)
      for (float x : t.vertices[i]) Put(&s, x);
    Put<uint16_t>(&s, 0);
  }
  return s;
}

std::string StlAscii(const Tube& t) {
  std::ostringstream s;
  s << "solid tube\n";
  for (const auto& f : t.triangles) {
    s << " facet normal 0 0 0\n  outer loop\n";
    for (int i : f) s << "   vertex " << t.vertices[i][0] << ' ' << t.vertices[i][1] << ' ' << t.vertices[i][2] << '\n';
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid tube\n";
  return s.str();
}

std::string Obj(const Tube& t) {
  std::ostringstream s;
  s << "# fuzz seed tube, units mm\n";
  for (const auto& v : t.vertices) s << "v " << v[0] << ' ' << v[1] << ' ' << v[2] << '\n';
  for (const auto& f : t.triangles) s << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << '\n';
  return s.str();
}

std::string CenterlineCsv(const Tube& t) {
  std::ostringstream s;
  s << "x_mm,y_mm,z_mm\n";
  for (const auto& p : t.centerline) s << p[0] << ',' << p[1] << ',' << p[2] << '\n';
  return s.str();
}

// ------------------------------ running cases ------------------------------

struct RunResult {
  bool timed_out = false;
  int signal = 0;     // the signal that ended it, 0: it exited
  int exit_code = 0;
  double seconds = 0;      // wall time
  double cpu_seconds = 0;  // user + system time of all its threads
  std::string err;         // its stderr
};

// CPU time so far of a running process (all threads), from /proc
double CpuSeconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(f)), {});
  const size_t close = stat.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0;
  std::istringstream rest(stat.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int k = 3; k <= 15 && rest >> field; ++k) {
    if (k == 14) utime = std::stoull(field);
    if (k == 15) stime = std::stoull(field);
  }
  return double(utime + stime) / sysconf(_SC_CLK_TCK);
}

// runs argv in its own process group, stdout and stderr into files in `dir`.
// The limit is on CPU time, so that a machine busy with other work does not
// turn a slow start into a hang; a process that spends 5x the limit in wall
// time without using the CPU (a deadlock) is a hang too. Either way the group
// is killed.
RunResult Run(const std::vector<std::string>& argv, const fs::path& dir, double timeout_s) {
  const std::string out_path = (dir / "stdout.txt").string(), err_path = (dir / "stderr.txt").string();
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    std::perror("fuzz_inputs: fork");
    std::exit(2);
  }
  if (pid == 0) {
    setpgid(0, 0);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = open("/dev/null", O_RDONLY);
    if (out < 0 || err < 0 || null < 0) _exit(127);
    dup2(null, 0), dup2(out, 1), dup2(err, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so the kill below cannot race the child's own call
  RunResult r;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t done = wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    if ((wall > timeout_s && CpuSeconds(pid) > timeout_s) || wall > 5 * timeout_s) {
      r.timed_out = true;
      kill(-pid, SIGKILL);
      wait4(pid, &status, 0, &usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.cpu_seconds = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                  1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  kill(-pid, SIGKILL);  // anything it left behind in its group
  if (!r.timed_out) {
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  }
  r.err = ReadBytes(err_path);
  return r;
}

// "" when the run is acceptable, else what is wrong with it
std::string Verdict(const RunResult& r, const std::vector<std::string>& names, double timeout_s) {
  char buf[96];
  if (r.timed_out || r.cpu_seconds > timeout_s) {
    std::snprintf(buf, sizeof buf, "hang: killed after %.1f s wall, %.1f s CPU", r.seconds, r.cpu_seconds);
    return buf;
  }
  if (r.signal) return std::string("ended by signal ") + strsignal(r.signal);
  for (const char* marker : {"AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer", "runtime error:"})
    if (r.err.find(marker) != std::string::npos) return std::string("sanitizer report (") + marker + ")";
  if (r.exit_code == 0) return "";
  if (r.exit_code != 1) return "exit code " + std::to_string(r.exit_code) + " (not a clean error)";
  if (r.err.find("colonsim: error: ") == std::string::npos) return "exit 1 without a 'colonsim: error:' message";
  for (const auto& n : names)
    if (r.err.find(n) != std::string::npos) return "";
  return "the error names none of its files";
}

// ------------------------------- mutations ---------------------------------

struct Mutation {
  std::string description;
  std::string bytes;
};

bool IsText(const std::string& bytes) {
  const size_t n = std::min<size_t>(bytes.size(), 4096);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = bytes[i];
    if (c < 9 || (c > 13 && c < 32) || c > 126) return false;
  }
  return true;
}

// values that break naive readers: negative, zero, huge, not finite, past int
const std::vector<std::string>& NastyNumbers() {
  static const std::vector<std::string> k = {"-1", "0", "1e309", "nan", "inf", "-inf", "99999999999",
                                             "2147483648", "-2147483649", "4294967295", "1e-320", "0x1p99",
                                             "", "-", "1.5.5", "18446744073709551616"};
  return k;
}

const std::vector<uint32_t>& NastyWords() {
  static const std::vector<uint32_t> k = {0u, 1u, 0xFFFFFFFFu, 0x7FFFFFFFu, 0x80000000u, 0x40000000u, 1000000000u,
                                          0x7FC00000u /* NaN */, 0x7F800000u /* inf */};
  return k;
}

// truncations: the empty file, a byte, a few header-sized prefixes (every
// one up to 400 bytes in a long run), and lengths spread over the whole file
std::vector<size_t> CutLengths(size_t size, int count, bool every_head, std::mt19937_64& rng) {
  std::vector<size_t> lens = {0, 1, 60, 200};
  if (every_head)
    for (size_t n = 2; n < 400; ++n) lens.push_back(n);
  for (int k = 0; k < count; ++k) lens.push_back(size * (k + 1) / (count + 1));
  for (int k = 0; k < count; ++k) lens.push_back(std::uniform_int_distribution<size_t>(0, size - 1)(rng));
  lens.push_back(size - 1);
  std::erase_if(lens, [size](size_t n) { return n >= size; });
  std::sort(lens.begin(), lens.end());
  lens.erase(std::unique(lens.begin(), lens.end()), lens.end());
  return lens;
}

// where mutations land: mostly in the first `head` bytes (headers, the first
// rows), the rest anywhere
size_t Where(const std::string& b, std::mt19937_64& rng) {
  const size_t head = std::min<size_t>(b.size(), 512);
  if (std::uniform_int_distribution<int>(0, 1)(rng) == 0)
    return std::uniform_int_distribution<size_t>(0, head - 1)(rng);
  return std::uniform_int_distribution<size_t>(0, b.size() - 1)(rng);
}

Mutation Mutate(const std::string& seed, bool text, std::mt19937_64& rng) {
  Mutation m{"", seed};
  std::string& b = m.bytes;
  const int how = std::uniform_int_distribution<int>(0, text ? 4 : 3)(rng);
  char d[160];
  if (how == 0) {  // a few random bytes
    const int n = std::uniform_int_distribution<int>(1, 4)(rng);
    std::string at;
    for (int k = 0; k < n; ++k) {
      const size_t i = Where(b, rng);
      b[i] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
      at += (k ? "," : "") + std::to_string(i);
    }
    m.description = "random bytes at " + at;
  } else if (how == 1) {  // one bit
    const size_t i = Where(b, rng);
    const int bit = std::uniform_int_distribution<int>(0, 7)(rng);
    b[i] = static_cast<char>(b[i] ^ (1 << bit));
    std::snprintf(d, sizeof d, "bit %d of byte %zu flipped", bit, i);
    m.description = d;
  } else if (how == 2) {  // a block deleted or repeated
    const size_t i = Where(b, rng);
    const size_t n = std::min<size_t>(b.size() - i, std::uniform_int_distribution<size_t>(1, 64)(rng));
    const bool repeat = std::uniform_int_distribution<int>(0, 1)(rng);
    if (repeat)
      b.insert(i, b.substr(i, n));
    else
      b.erase(i, n);
    std::snprintf(d, sizeof d, "%zu bytes at %zu %s", n, i, repeat ? "repeated" : "deleted");
    m.description = d;
  } else if (how == 3) {  // a 32-bit word: counts and sizes of binary headers
    const size_t i = std::min(Where(b, rng), b.size() >= 4 ? b.size() - 4 : 0);
    const uint32_t w = NastyWords()[std::uniform_int_distribution<size_t>(0, NastyWords().size() - 1)(rng)];
    if (b.size() >= 4) std::memcpy(&b[i], &w, 4);
    std::snprintf(d, sizeof d, "word 0x%08x written at %zu", w, i);
    m.description = d;
  } else {  // text: a number replaced by a nasty one
    std::vector<std::pair<size_t, size_t>> numbers;  // start, length
    for (size_t i = 0; i < b.size();) {
      if (std::isdigit(static_cast<unsigned char>(b[i])) || b[i] == '-') {
        size_t j = i + 1;
        while (j < b.size() && (std::isalnum(static_cast<unsigned char>(b[j])) || b[j] == '.' || b[j] == '-' ||
                                b[j] == '+'))
          ++j;
        numbers.emplace_back(i, j - i);
        i = j;
      } else {
        ++i;
      }
    }
    if (numbers.empty()) return Mutate(seed, false, rng);
    // half of them among the first 64 numbers (header counts, the first rows)
    const size_t pick = std::uniform_int_distribution<int>(0, 1)(rng)
                            ? std::uniform_int_distribution<size_t>(0, std::min<size_t>(numbers.size(), 64) - 1)(rng)
                            : std::uniform_int_distribution<size_t>(0, numbers.size() - 1)(rng);
    const std::string& v = NastyNumbers()[std::uniform_int_distribution<size_t>(0, NastyNumbers().size() - 1)(rng)];
    const auto [at, len] = numbers[pick];
    m.description = "number '" + b.substr(at, len) + "' at " + std::to_string(at) + " -> '" + v + "'";
    b.replace(at, len, v);
  }
  return m;
}

// a checkpoint mutated in its header and given a valid CRC again, so the
// reader gets past the CRC to the fields behind it
Mutation MutateCheckpointFields(const std::string& seed, std::mt19937_64& rng) {
  Mutation m{"", seed};
  std::string& b = m.bytes;
  // magic 8, version 4, the net config's int32 fields, buffer size, Adam flag
  // and step: the first 64 bytes
  const size_t i = std::uniform_int_distribution<size_t>(12, 60)(rng) & ~size_t{3};
  const uint32_t w = NastyWords()[std::uniform_int_distribution<size_t>(0, NastyWords().size() - 1)(rng)];
  std::memcpy(&b[i], &w, 4);
  const uint32_t crc = colonsim::nn::Crc32(b.data(), b.size() - 4);
  std::memcpy(&b[b.size() - 4], &crc, 4);
  char d[96];
  std::snprintf(d, sizeof d, "word 0x%08x written at %zu, CRC made valid", w, i);
  m.description = d;
  return m;
}

// ------------------------------- the kinds ---------------------------------

struct Kind {
  std::string name;
  fs::path seed;          // the file mutated
  std::string file_name;  // its name in the case folder
  // the command for the mutated file at `file` in case folder `dir`
  std::function<std::vector<std::string>(const fs::path& file, const fs::path& dir)> command;
  bool fix_crc = false;  // also checkpoint field mutations with a valid CRC
};

struct Tally {
  int cases = 0, failures = 0;
  std::map<std::string, int> exits;  // "0", "1", "signal N", "hang", ...
  double max_s = 0, max_cpu_s = 0;
  std::string slowest;
};

std::string ExitKey(const RunResult& r) {
  if (r.timed_out) return "hang";
  if (r.signal) return "signal " + std::to_string(r.signal);
  return "exit " + std::to_string(r.exit_code);
}

class Fuzzer {
 public:
  explicit Fuzzer(Options o) : o_(std::move(o)), rng_(o_.seed) {}

  int Main() {
    fs::remove_all(o_.work / "cases");
    fs::remove_all(o_.work / "failures");
    fs::create_directories(o_.work / "cases");
    fs::create_directories(o_.work / "failures");
    MakeSeeds();
    const int cuts = o_.long_run ? 40 : 2;
    const int mutations = o_.long_run ? 200 : 5;
    for (const Kind& k : Kinds()) {
      if (!o_.kinds.empty() && std::find(o_.kinds.begin(), o_.kinds.end(), k.name) == o_.kinds.end()) continue;
      const std::string seed = ReadBytes(k.seed);
      const bool text = IsText(seed);
      std::vector<Mutation> ms;
      for (size_t n : CutLengths(seed.size(), cuts, o_.long_run, rng_))
        ms.push_back({"cut to " + std::to_string(n) + " of " + std::to_string(seed.size()) + " bytes",
                      seed.substr(0, n)});
      for (int i = 0; i < mutations; ++i) ms.push_back(Mutate(seed, text, rng_));
      // checkpoint fields behind a valid CRC: a long run only, as a file
      // with a valid CRC and a bad header takes deliberate forging
      if (k.fix_crc && o_.long_run)
        for (int i = 0; i < mutations; ++i) ms.push_back(MutateCheckpointFields(seed, rng_));
      for (const Mutation& m : ms) RunCase(k, m);
      // each kind's line as it ends: a long run stopped early still tells
      PrintTally(k.name, tallies_[k.name]);
    }
    Report();
    return total_.failures == 0 ? 0 : 1;
  }

 private:
  fs::path Seeds() const { return o_.work / "seeds"; }

  // the tube in every mesh format, its centreline and landmarks, a short
  // config, and an eval of it for the trajectory and summary files
  void MakeSeeds() {
    fs::remove_all(Seeds());
    fs::create_directories(Seeds());
    const Tube t = MakeTube();
    WriteBytes(Seeds() / "tube.ply", PlyAscii(t));
    WriteBytes(Seeds() / "tube_bin.ply", PlyBinary(t));
    WriteBytes(Seeds() / "tube.stl", StlBinary(t));
    WriteBytes(Seeds() / "tube_ascii.stl", StlAscii(t));
    WriteBytes(Seeds() / "tube.obj", Obj(t));
    WriteBytes(Seeds() / "tube_centerline.csv", CenterlineCsv(t));
    WriteBytes(Seeds() / "tube_landmarks.csv", "name,arc_mm\nrectum,0.0\nsigmoid,100.0\ncaecum,230.0\n");
    // five steps an episode; every other key keeps its documented default
    WriteBytes(Seeds() / "short.yaml", "env:\n  horizon_steps: 5\n");
    const RunResult r = Run({o_.colonsim, "eval", "--colon", (Seeds() / "tube.ply").string(), "--episodes", "1",
                             "--config", (Seeds() / "short.yaml").string(), "--out", (Seeds() / "eval").string()},
                            Seeds(), 60 * o_.timeout_s);
    if (r.timed_out || r.signal || r.exit_code != 0) {
      std::fprintf(stderr, "fuzz_inputs: the seed eval failed (%s):\n%s\n", ExitKey(r).c_str(), r.err.c_str());
      std::exit(2);
    }
  }

  std::vector<Kind> Kinds() const {
    const std::string bin = o_.colonsim, seeds = Seeds().string();
    const std::string centerline = (Seeds() / "tube_centerline.csv").string();
    auto info = [bin, centerline](const fs::path& f, const fs::path&) {
      return std::vector<std::string>{bin, "colons", "info", f.string(), "--centerline", centerline};
    };
    std::vector<Kind> k;
    k.push_back({"ply_ascii", Seeds() / "tube.ply", "mesh.ply", info});
    k.push_back({"ply_binary", Seeds() / "tube_bin.ply", "mesh.ply", info});
    k.push_back({"stl_binary", Seeds() / "tube.stl", "mesh.stl", info});
    k.push_back({"stl_ascii", Seeds() / "tube_ascii.stl", "mesh.stl", info});
    k.push_back({"obj", Seeds() / "tube.obj", "mesh.obj", info});
    k.push_back({"centerline_csv", Seeds() / "tube_centerline.csv", "centerline.csv",
                 [bin, seeds](const fs::path& f, const fs::path&) {
                   return std::vector<std::string>{bin, "colons", "info", seeds + "/tube.ply", "--centerline",
                                                   f.string()};
                 }});
    // landmarks are found beside the mesh: the case folder gets the mesh too
    k.push_back({"landmarks_csv", Seeds() / "tube_landmarks.csv", "tube_landmarks.csv",
                 [bin, seeds](const fs::path&, const fs::path& dir) {
                   fs::copy_file(seeds + "/tube.ply", dir / "tube.ply");
                   fs::copy_file(seeds + "/tube_centerline.csv", dir / "tube_centerline.csv");
                   return std::vector<std::string>{bin, "colons", "info", (dir / "tube.ply").string()};
                 }});
    k.push_back({"checkpoint", fs::path(COLONSIM_ROOT) / "assets/policies/dvc_c0.ckpt", "policy.ckpt",
                 [bin, seeds](const fs::path& f, const fs::path& dir) {
                   return std::vector<std::string>{bin, "eval", "--colon", seeds + "/tube.ply", "--controller",
                                                   "policy:" + f.string(), "--episodes", "1", "--config",
                                                   seeds + "/short.yaml", "--out", (dir / "eval").string()};
                 },
                 true});
    k.push_back({"yaml_config", fs::path(COLONSIM_ROOT) / "configs/env.yaml", "config.yaml",
                 [bin, seeds](const fs::path& f, const fs::path& dir) {
                   return std::vector<std::string>{bin, "render", "--colon", seeds + "/tube.ply", "--size", "16",
                                                   "--config", f.string(), "--out", (dir / "view.png").string()};
                 }});
    k.push_back({"trajectory_csv", Seeds() / "eval/trajectory_0.csv", "trajectory_0.csv",
                 [bin, seeds](const fs::path& f, const fs::path& dir) {
                   return std::vector<std::string>{bin, "render", "--colon", seeds + "/tube.ply", "--size", "16",
                                                   "--trajectory", f.string(), "--row", "0", "--out",
                                                   (dir / "view.png").string()};
                 }});
    k.push_back({"summary_json", Seeds() / "eval/summary.json", "summary.json",
                 [bin](const fs::path& f, const fs::path& dir) {
                   return std::vector<std::string>{bin, "table", f.string(), "--out", (dir / "table").string()};
                 }});
    k.push_back({"summary_json_check", Seeds() / "eval/summary.json", "summary.json",
                 [bin](const fs::path& f, const fs::path&) {
                   return std::vector<std::string>{bin, "check", f.string(), "--limits",
                                                   COLONSIM_ROOT "/assets/policies/dvc_c0_limits.yaml"};
                 }});
    return k;
  }

  void RunCase(const Kind& k, const Mutation& m) {
    const fs::path dir = o_.work / "cases" / (k.name + "_" + std::to_string(tallies_[k.name].cases));
    fs::create_directories(dir);
    const fs::path file = dir / k.file_name;
    WriteBytes(file, m.bytes);
    const std::vector<std::string> argv = k.command(file, dir);
    const RunResult r = Run(argv, dir, o_.timeout_s);
    // an error may name any file the case gave it (the mutated one, or the
    // mesh a mutated config refuses)
    std::vector<std::string> names = {file.filename().string()};
    for (size_t i = 1; i < argv.size(); ++i) {
      const std::string a = argv[i].rfind("policy:", 0) == 0 ? argv[i].substr(7) : argv[i];
      if (fs::is_regular_file(a)) names.push_back(fs::path(a).filename().string());
    }
    const std::string wrong = Verdict(r, names, o_.timeout_s);
    for (Tally* t : {&tallies_[k.name], &total_}) {
      ++t->cases;
      ++t->exits[ExitKey(r)];
      if (!wrong.empty()) ++t->failures;
      if (r.seconds > t->max_s) t->max_s = r.seconds;
      if (r.cpu_seconds > t->max_cpu_s) t->max_cpu_s = r.cpu_seconds, t->slowest = k.name + ": " + m.description;
    }
    if (wrong.empty()) {
      fs::remove_all(dir);
      return;
    }
    const fs::path keep = o_.work / "failures" / dir.filename();
    fs::remove_all(keep);
    fs::rename(dir, keep);
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    WriteBytes(keep / "command.txt", cmd + "\n" + m.description + "\n" + wrong + "\n");
    std::string tail = r.err.substr(r.err.size() > 1500 ? r.err.size() - 1500 : 0);
    std::printf("FAIL %s (%s): %s, %.2f s wall, %.2f s CPU\n  kept in %s\n  stderr: %s\n", k.name.c_str(),
                m.description.c_str(), wrong.c_str(), r.seconds, r.cpu_seconds, keep.c_str(), tail.c_str());
    std::fflush(stdout);
  }

  static void PrintTally(const std::string& name, const Tally& t) {
    std::string exits;
    for (const auto& [key, n] : t.exits) exits += (exits.empty() ? "" : ", ") + key + ": " + std::to_string(n);
    std::printf("%-20s %6d %6d  %-40s %.2f / %.2f\n", name.c_str(), t.cases, t.failures, exits.c_str(), t.max_cpu_s,
                t.max_s);
    std::fflush(stdout);
  }

  void Report() const {
    std::printf("\n%-20s %6s %6s  %-40s %s\n", "kind", "cases", "fail", "exits", "max CPU s / wall s");
    for (const auto& [name, t] : tallies_) PrintTally(name, t);
    PrintTally("all", total_);
    std::printf("slowest case (CPU): %s (%.2f s)\n", total_.slowest.c_str(), total_.max_cpu_s);
  }

  Options o_;
  std::mt19937_64 rng_;
  std::map<std::string, Tally> tallies_;
  Tally total_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "fuzz_inputs: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--colonsim") {
      o.colonsim = value();
    } else if (a == "--work") {
      o.work = value();
    } else if (a == "--long") {
      o.long_run = true;
    } else if (a == "--seed") {
      o.seed = std::stoull(value());
    } else if (a == "--timeout-s") {
      o.timeout_s = std::stod(value());
    } else if (a == "--kinds") {
      std::stringstream s(value());
      for (std::string k; std::getline(s, k, ',');) o.kinds.push_back(k);
    } else {
      std::fprintf(stderr,
                   "usage: fuzz_inputs --colonsim BIN --work DIR [--long] [--seed N] [--timeout-s T] "
                   "[--kinds ply_ascii,...]\n");
      return 2;
    }
  }
  if (o.colonsim.empty() || o.work.empty()) {
    std::fprintf(stderr, "fuzz_inputs: give --colonsim BIN and --work DIR\n");
    return 2;
  }
  std::printf("fuzz_inputs: %s run, seed %llu, %.1f s of CPU per case\n", o.long_run ? "long" : "CI",
              static_cast<unsigned long long>(o.seed), o.timeout_s);
  std::fflush(stdout);
  return Fuzzer(o).Main();
}
