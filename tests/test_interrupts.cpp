// Interrupts and full disks (issue 11): Ctrl-C, SIGTERM and SIGHUP during every long command
// exit 130, 143 or 129 with no temporary file left and an existing output untouched; a full
// disk (a small tmpfs in a private mount namespace) gives exit 1 and the old output intact.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fss/ar/synthetic.h"
#include "test_util.h"

namespace fs = std::filesystem;
using fss::test::slurp;
using fss::test::TempDir;

namespace {

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Runs `fss ARGS...` with its output in `log`; returns the child's pid.
pid_t spawn_fss(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  std::vector<char*> argv{const_cast<char*>(FSS_CLI)};
  for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  if (!::freopen("/dev/null", "w", stdout) || !::freopen(log.c_str(), "w", stderr)) ::_exit(126);
  ::execv(FSS_CLI, argv.data());
  ::_exit(127);
}

// Every file below `dir` whose name marks it as an fss temporary (".NAME.PID.N.tmp...").
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 1 && n[0] == '.' && n.find(".tmp") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

bool wait_until(const std::function<bool()>& ready, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return ready();
}

struct Ended {
  bool exited = false;
  int code = -1;
};

// Sends `sig` once `ready` holds (or after `seconds`), with the child still at work, and
// waits for it. Fails the test when the child ended before the signal could reach it.
Ended interrupt_when(pid_t pid, int sig, const std::function<bool()>& ready, double seconds,
                     const fs::path& log) {
  wait_until(ready, seconds);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the command ended before the signal; make its work longer\n"
                                                 << slurp(log);
  ::kill(pid, sig);
  ::waitpid(pid, &status, 0);
  Ended e;
  e.exited = WIFEXITED(status);
  e.code = e.exited ? WEXITSTATUS(status) : -WTERMSIG(status);
  return e;
}

// A scene whose reference takes minutes: time enough to interrupt it.
const char* kSlowScene = R"([render]
width = 320
height = 240
shadow_map_size = 256
reference_samples = 65536
[camera]
position = [0.0, 2.2, 2.6]
target = [0.0, 0.2, 0.0]
[receiver]
size = [5.0, 5.0]
[[object]]
shape = "sphere"
radius = 0.3
position = [0.0, 0.55, 0.0]
[[light]]
type = "rect"
center = [-0.4, 2.0, -0.3]
normal = [0.0, -1.0, 0.0]
size = [0.8, 0.8]
parts = 16
)";

}  // namespace

// The CPU reference render: SIGTERM exits 143, the old output stays, no temporary is left.
TEST(Interrupts, ReferenceRenderExits143AndKeepsTheOldOutput) {
  TempDir dir("fss_int_ref");
  write(dir / "s.toml", kSlowScene);
  write(dir / "out.png", "old");
  const pid_t pid = spawn_fss({"render", (dir / "s.toml").string(), "--technique", "reference", "-o",
                               (dir / "out.png").string()},
                              dir / "log");
  Ended e = interrupt_when(pid, SIGTERM, [] { return false; }, 1.5, dir / "log");
  EXPECT_TRUE(e.exited);
  EXPECT_EQ(e.code, 143) << slurp(dir / "log");
  EXPECT_EQ(slurp(dir / "out.png"), "old");
  EXPECT_TRUE(temporaries(dir.path()).empty());
  EXPECT_NE(slurp(dir / "log").find("interrupted by SIGTERM"), std::string::npos) << slurp(dir / "log");
}

// Ctrl-C while `fss ar synth-video` writes its MP4: exit 130, the temporary MP4 removed.
TEST(Interrupts, SyntheticVideoExits130WithNoTemporary) {
  TempDir dir("fss_int_synth");
  write(dir / "v.mp4", "old");
  const pid_t pid = spawn_fss({"ar", "synth-video", "-o", (dir / "v.mp4").string(), "--frames", "20000",
                               "--intrinsics-out", (dir / "v.yml").string()},
                              dir / "log");
  Ended e = interrupt_when(pid, SIGINT, [&] { return !temporaries(dir.path()).empty(); }, 60, dir / "log");
  EXPECT_TRUE(e.exited);
  EXPECT_EQ(e.code, 130) << slurp(dir / "log");
  EXPECT_EQ(slurp(dir / "v.mp4"), "old");
  EXPECT_FALSE(fs::exists(dir / "v.yml"));  // the command's other output does not land alone
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

// SIGHUP (the terminal closed) during `fss ar --video`: exit 129, nothing replaced.
TEST(Interrupts, ArVideoExits129AndKeepsTheOldOutput) {
  TempDir dir("fss_int_ar");
  const fs::path clip = dir / "board.mp4", calib = dir / "board.yml";
  fss::SyntheticVideo o;
  o.frames = 300;
  fss::write_synthetic_board_video(clip, calib, {}, o);
  write(dir / "scene.toml", std::string("[ar]\n[render]\nshadow_map_size = 256\n"
                                         "[[object]]\nshape = \"sphere\"\nradius = 0.02\nposition = [0.1, 0.02, 0.06]\n"
                                         "[[light]]\ntype = \"rect\"\ncenter = [0.1, 0.5, 0.1]\nnormal = [0.0, -1.0, 0.0]\n"
                                         "size = [0.1, 0.1]\nparts = 4\n"));
  write(dir / "out.mp4", "old");
  const pid_t pid = spawn_fss({"ar", (dir / "scene.toml").string(), "--video", clip.string(), "--intrinsics",
                               calib.string(), "-o", (dir / "out.mp4").string(), "--pose-out",
                               (dir / "poses.csv").string()},
                              dir / "log");
  Ended e = interrupt_when(pid, SIGHUP, [&] { return !temporaries(dir.path()).empty(); }, 60, dir / "log");
  EXPECT_TRUE(e.exited);
  EXPECT_EQ(e.code, 129) << slurp(dir / "log");
  EXPECT_EQ(slurp(dir / "out.mp4"), "old");
  EXPECT_FALSE(fs::exists(dir / "poses.csv"));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

// `fss eval` and `fss fis fit` spend their time on references, `fss bench` on models and
// frames: interrupted there, the old results stay whole and no temporary is left (the caches
// may hold finished entries).
TEST(Interrupts, EvalFitAndBenchExitWithTheSignalsCode) {
  TempDir dir("fss_int_eval");
  write(dir / "s.toml", kSlowScene);
  fs::create_directories(dir / "ev");
  write(dir / "ev" / "results.csv", "old");
  pid_t pid = spawn_fss({"eval", (dir / "s.toml").string(), "--techniques", "hard", "-o", (dir / "ev").string()},
                        dir / "log");
  Ended e = interrupt_when(pid, SIGINT, [] { return false; }, 1.5, dir / "log");
  EXPECT_EQ(e.code, 130) << slurp(dir / "log");
  EXPECT_EQ(slurp(dir / "ev" / "results.csv"), "old");
  EXPECT_TRUE(temporaries(dir.path()).empty());

  pid = spawn_fss({"fis", "fit", (dir / "s.toml").string(), "-o", (dir / "fit.fll").string(), "--cache",
                   (dir / "cache").string()},
                  dir / "log");
  e = interrupt_when(pid, SIGTERM, [] { return false; }, 1.5, dir / "log");
  EXPECT_EQ(e.code, 143) << slurp(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "fit.fll"));
  EXPECT_TRUE(temporaries(dir.path()).empty());

  // fss bench, while it builds its models or times frames: no bench.csv, no temporary.
  const fs::path meshes = fs::path(FSS_SOURCE_DIR) / "data" / "meshes";
  if (!fs::exists(meshes / "bunny00.off")) GTEST_SKIP() << "CGAL's meshes are missing (run scripts/setup.sh)";
  pid = spawn_fss({"bench", "--models", meshes.string(), "-o", (dir / "b").string(), "--scale-counts", "0.01",
                   "--frames", "100000", "--width", "64", "--height", "36"},
                  dir / "log");
  e = interrupt_when(pid, SIGTERM, [] { return false; }, 3.0, dir / "log");
  EXPECT_EQ(e.code, 143) << slurp(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "b" / "bench.csv"));
  EXPECT_TRUE(temporaries(dir.path()).empty());
}

namespace {

// Runs `command` as root of a private mount namespace (unshare -rm) with a 512 KiB tmpfs on
// $D that is already full and holds an old $D/NAME ($O); FSS is the command line, $R the
// test's folder. Returns false when namespaces are not available here.
bool run_on_full_disk(const TempDir& dir, const std::string& name, const std::string& command) {
  if (std::system("unshare -rm true >/dev/null 2>&1") != 0) return false;
  write(dir / "run.sh", "set -u\nmount -t tmpfs -o size=512k tmpfs \"$D\" || exit 99\n"
                        "O=\"$D/" + name + "\"\nprintf old > \"$O\"\n"
                        "dd if=/dev/zero of=\"$D/fill\" bs=4096 >/dev/null 2>&1\n" +
                            command +
                            " 2> \"$R/err\"\necho $? > \"$R/rc\"\ncat \"$O\" > \"$R/old\"\n"
                            "LC_ALL=C ls -A \"$D\" | LC_ALL=C sort > \"$R/listing\"\n");
  fs::create_directories(dir / "disk");
  const std::string cmd = "D='" + (dir / "disk").string() + "' R='" + dir.path().string() + "' FSS='" + FSS_CLI +
                          "' unshare -rm sh '" + (dir / "run.sh").string() + "' 2>'" + (dir / "log").string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "log");
  return true;
}

}  // namespace

// A full disk: exit 1 naming the output, the old file as it was, nothing else left behind.
TEST(FullDisk, RenderPlotAndVideoExit1AndKeepTheOldOutput) {
  const std::string scene = (fs::path(FSS_SOURCE_DIR) / "scenes" / "sphere_over_plane.toml").string();
  const std::vector<std::pair<std::string, std::string>> commands{
      {"out.png", "\"$FSS\" render '" + scene + "' --technique hard -o \"$O\""},
      {"plot.png", "\"$FSS\" fis plot paper -o \"$O\""},
      {"clip.mp4", "\"$FSS\" ar synth-video --frames 60 -o \"$O\""},
  };
  for (const auto& [name, command] : commands) {
    TempDir dir("fss_full_disk");
    if (!run_on_full_disk(dir, name, command)) GTEST_SKIP() << "no private mount namespaces here (unshare -rm)";
    const std::string err = slurp(dir / "err");
    EXPECT_EQ(slurp(dir / "rc"), "1\n") << name << ": " << err;
    EXPECT_EQ(slurp(dir / "old"), "old") << name;
    const std::string listing = name < std::string("fill") ? name + "\nfill\n" : "fill\n" + name + "\n";
    EXPECT_EQ(slurp(dir / "listing"), listing) << name << ": something was left on the disk";
    EXPECT_NE(err.find(name), std::string::npos) << name << ": the message names the output: " << err;
  }
}
