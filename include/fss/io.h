#pragma once
// Output files. Every file fss writes goes through write_file_atomic or temporary_path_for +
// commit_file: the bytes go to a temporary file beside the target, which is renamed over it
// only once complete, so a failed run never leaves a partial file and never clobbers an
// existing one.
//
// Temporaries are registered while they exist, so that install_interrupt_cleanup's handler
// can remove them when SIGINT, SIGTERM or SIGHUP ends the process (exit 130, 143, 129).
// An OutputBatch makes the outputs of one command land together: while one is open, commits
// are held back until OutputBatch::commit, and a batch destroyed uncommitted (an exception,
// an error) removes every file it holds, so either all of a command's outputs change or none.
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fss {

// When a write to the target becomes visible.
enum class Commit {
  with_batch,  // at the open OutputBatch's commit (now, when none is open)
  now,         // at once, batch or not: caches that a later run may reuse even if this one fails
};

// Throws RuntimeError naming the path when the folder is missing or the write fails.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes,
                       Commit when = Commit::with_batch);

// A temporary path beside `path` (same folder, so rename is atomic) that no other process
// picks, ending in `suffix` (a video keeps ".mp4" so that FFmpeg picks the container), and
// short enough for any target name the file system accepts. It is registered for removal on
// an interrupt; the caller writes it and then calls commit_file or discard_temporary.
std::filesystem::path temporary_path_for(const std::filesystem::path& path,
                                         std::string_view suffix = ".tmp");
// Renames `tmp` over `path` (held back while an OutputBatch is open, unless `when` is now);
// removes `tmp` and throws RuntimeError on failure.
void commit_file(const std::filesystem::path& tmp, const std::filesystem::path& path,
                 Commit when = Commit::with_batch);
// Removes a temporary and forgets it.
void discard_temporary(const std::filesystem::path& tmp) noexcept;
// Registers a scratch file or folder made some other way (a folder is removed after the
// files registered in it) for removal on an interrupt; forget_temporary unregisters it.
void register_temporary(const std::filesystem::path& path);
void forget_temporary(const std::filesystem::path& path) noexcept;

// The outputs of one command, landing together (see the top of this file). One at a time.
class OutputBatch {
 public:
  OutputBatch();
  ~OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  // Renames every held file into place, in the order they were written.
  void commit();

 private:
  friend void commit_file(const std::filesystem::path&, const std::filesystem::path&, Commit);
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> held_;  // tmp, target
};

// A helper program (gnuplot) that the interrupt handler stops and waits for before it
// removes the temporaries, so that it cannot write one after; 0 when none runs.
void set_interrupt_child(int pid) noexcept;

// SIGINT, SIGTERM and SIGHUP stop the helper program, remove every registered temporary,
// print one line and exit with 128 + the signal number (130, 143, 129); nothing is committed.
// Called once by main().
void install_interrupt_cleanup();

// Whole file as text; throws InputError naming the path when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

// Output names are checked before any work: `path` must name a file (not a folder) in a folder
// that exists; `what` is the option, as in "-o out.png: folder x does not exist".
void check_output_path(const std::filesystem::path& path, const std::string& what);
// An output that is an input, or two outputs that are one file, would be lost: InputError
// naming both, nothing written. Pairs are (option or role, path); empty paths are skipped.
// Paths compare after resolving "..", "." and symlinks, whether or not the output exists.
void check_outputs_apart(const std::vector<std::pair<std::string, std::filesystem::path>>& outputs,
                         const std::vector<std::pair<std::string, std::filesystem::path>>& inputs);

}  // namespace fss
