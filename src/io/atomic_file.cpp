#include <pthread.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <climits>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include <fmt/format.h>

#include "fss/error.h"
#include "fss/io.h"

namespace fss {
namespace fs = std::filesystem;

namespace {

// The registry of live temporaries, readable from a signal handler: fixed slots of plain
// bytes, each published by an atomic state, so the handler needs neither locks nor the heap.
enum SlotState : int { kFree = 0, kClaimed = 1, kLive = 2 };
struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
constexpr std::size_t kSlots = 256;  // far more than any command holds at once
std::array<Slot, kSlots> g_slots;

void registry_add(const fs::path& p) {
  const std::string s = fs::absolute(p).string();
  if (s.size() >= PATH_MAX) return;
  for (auto& slot : g_slots)  // registered once, however often asked
    if (slot.state.load(std::memory_order_acquire) == kLive && s == slot.path) return;
  for (auto& slot : g_slots) {
    int expected = kFree;
    if (slot.state.compare_exchange_strong(expected, kClaimed, std::memory_order_acquire)) {
      std::memcpy(slot.path, s.c_str(), s.size() + 1);
      slot.state.store(kLive, std::memory_order_release);
      return;
    }
  }
  // All slots taken: the file is still removed on every normal path, only not on a signal.
}

void registry_remove(const fs::path& p) noexcept {
  std::error_code ec;
  const std::string s = fs::absolute(p, ec).string();
  for (auto& slot : g_slots) {
    if (slot.state.load(std::memory_order_acquire) != kLive || s != slot.path) continue;
    int expected = kLive;
    if (slot.state.compare_exchange_strong(expected, kClaimed, std::memory_order_acquire))
      slot.state.store(kFree, std::memory_order_release);
    return;
  }
}

std::atomic<int> g_child{0};

extern "C" void on_interrupt(int sig) {
  // Only async-signal-safe calls: kill, waitpid, unlink, rmdir, write, _exit. The helper first
  // (it may be writing a temporary), then files, then the folders that held them (rmdir of a
  // file and unlink of a folder fail harmlessly).
  if (const int child = g_child.load(); child > 0) {
    ::kill(child, SIGTERM);
    ::waitpid(child, nullptr, 0);
  }
  for (auto& slot : g_slots)
    if (slot.state.load(std::memory_order_acquire) == kLive) ::unlink(slot.path);
  for (auto& slot : g_slots)
    if (slot.state.load(std::memory_order_acquire) == kLive) ::rmdir(slot.path);
  const char* name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
  char line[96] = "\nfss: interrupted by ";
  std::strcat(line, name);
  std::strcat(line, "; nothing written\n");
  [[maybe_unused]] auto n = ::write(STDERR_FILENO, line, std::strlen(line));
  ::_exit(128 + sig);
}

std::mutex g_batch_mutex;
OutputBatch* g_batch = nullptr;

void rename_into_place(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    discard_temporary(tmp);
    throw RuntimeError(fmt::format("{}: cannot write: {}", path.string(), ec.message()));
  }
  forget_temporary(tmp);
}

}  // namespace

void register_temporary(const fs::path& path) { registry_add(path); }
void set_interrupt_child(int pid) noexcept { g_child.store(pid); }
void forget_temporary(const fs::path& path) noexcept { registry_remove(path); }

void discard_temporary(const fs::path& tmp) noexcept {
  std::error_code ec;
  fs::remove(tmp, ec);
  registry_remove(tmp);
}

fs::path temporary_path_for(const fs::path& path, std::string_view suffix) {
  static std::atomic<unsigned> counter{0};
  // The target's name is cut so that the temporary's name stays within NAME_MAX (255 bytes)
  // for any target name that fits itself.
  std::string name = path.filename().string();
  if (name.size() > 200) name.resize(200);
  auto tmp = path.parent_path() / fmt::format(".{}.{}.{}{}", name, ::getpid(), counter++, suffix);
  registry_add(tmp);
  return tmp;
}

void commit_file(const fs::path& tmp, const fs::path& path, Commit when) {
  if (when == Commit::with_batch) {
    std::lock_guard lock(g_batch_mutex);
    if (g_batch) {
      g_batch->held_.emplace_back(tmp, path);
      return;
    }
  }
  rename_into_place(tmp, path);
}

OutputBatch::OutputBatch() {
  std::lock_guard lock(g_batch_mutex);
  if (g_batch) throw std::logic_error("OutputBatch: one is already open");
  g_batch = this;
}

OutputBatch::~OutputBatch() {
  std::lock_guard lock(g_batch_mutex);
  if (g_batch == this) g_batch = nullptr;
  for (auto& [tmp, path] : held_) discard_temporary(tmp);
}

void OutputBatch::commit() {
  {
    std::lock_guard lock(g_batch_mutex);
    if (g_batch == this) g_batch = nullptr;
  }
  auto held = std::move(held_);
  held_.clear();
  // The renames are not interrupted: a signal now waits until every output has landed, so
  // a command's outputs change all together or (before this point) not at all.
  sigset_t block, previous;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
  pthread_sigmask(SIG_BLOCK, &block, &previous);
  struct Restore {
    sigset_t* mask;
    ~Restore() { pthread_sigmask(SIG_SETMASK, mask, nullptr); }
  } restore{&previous};
  for (std::size_t i = 0; i < held.size(); ++i) {
    try {
      rename_into_place(held[i].first, held[i].second);
    } catch (...) {
      for (std::size_t j = i + 1; j < held.size(); ++j) discard_temporary(held[j].first);
      throw;
    }
  }
}

void install_interrupt_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&sa.sa_mask, sig);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

void write_file_atomic(const fs::path& path, std::string_view bytes, Commit when) {
  auto dir = path.parent_path();
  if (!dir.empty() && !fs::is_directory(dir))
    throw RuntimeError(fmt::format("{}: cannot write: folder {} does not exist", path.string(),
                                   dir.string()));
  auto tmp = temporary_path_for(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    out.close();  // close() is where a full disk shows for a file that fit in the buffer
    if (!out) {
      discard_temporary(tmp);
      throw RuntimeError(fmt::format("{}: cannot write (disk full or no permission)", path.string()));
    }
  }
  commit_file(tmp, path, when);
}

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void check_output_path(const fs::path& p, const std::string& what) {
  if (p.filename().empty() || fs::is_directory(p))
    throw InputError(fmt::format("{} {}: expected a file name, got a folder", what, p.string()));
  fs::path dir = p.parent_path();
  if (!dir.empty() && !fs::is_directory(dir))
    throw InputError(fmt::format("{} {}: folder {} does not exist", what, p.string(), dir.string()));
}

void check_outputs_apart(const std::vector<std::pair<std::string, fs::path>>& outputs,
                         const std::vector<std::pair<std::string, fs::path>>& inputs) {
  // weakly_canonical resolves "..", "." and symlinks of the parts that exist, so two spellings
  // of one file compare equal whether or not the output exists yet.
  auto same = [](const fs::path& a, const fs::path& b) {
    std::error_code ea, eb;
    const fs::path ca = fs::weakly_canonical(fs::absolute(a), ea), cb = fs::weakly_canonical(fs::absolute(b), eb);
    return !ea && !eb && ca == cb;
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].second.empty()) continue;
    for (const auto& [what, in] : inputs)
      if (!in.empty() && same(outputs[i].second, in))
        throw InputError(fmt::format("{} {}: is the {} this command reads; expected another file, "
                                     "nothing written", outputs[i].first, outputs[i].second.string(), what));
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second.empty() && same(outputs[i].second, outputs[j].second))
        throw InputError(fmt::format("{} {}: is also {}; expected a file of its own, nothing written",
                                     outputs[i].first, outputs[i].second.string(), outputs[j].first));
  }
}

}  // namespace fss
