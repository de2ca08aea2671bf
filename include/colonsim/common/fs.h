// Whole-file reads and atomic writes. Every failure throws colonsim::Error
// naming the file, the operating system's reason and a hint, so a full disk or
// a read-only folder reads as what it is.
#ifndef COLONSIM_COMMON_FS_H_
#define COLONSIM_COMMON_FS_H_

#include <string>
#include <string_view>

namespace colonsim {

// writes `bytes` to a new temporary file beside `path`, flushes it to disk and
// renames it over `path`, so a reader sees the old file or the new one, never
// a part. On any failure the temporary file is removed and a file already at
// `path` is left as it was.
void WriteFileAtomic(const std::string& path, std::string_view bytes);

// the whole file; `what` names its kind in the error ("checkpoint") when it is
// missing or unreadable
std::string ReadFile(const std::string& path, std::string_view what = "file");

// "No space left on device; hint: free some disk space" and the like: the
// reason for errno `err` and what usually fixes it
std::string OsReason(int err);

}  // namespace colonsim

#endif  // COLONSIM_COMMON_FS_H_
