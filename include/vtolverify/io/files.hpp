#pragma once
// Files: every output is written to a temporary name in the same directory, fsync'ed and
// renamed into place, so a reader (or a later run after a kill) never sees half a file;
// and numbers are written in a form that reads back exactly.
#include <filesystem>
#include <string>

namespace vtol {

/// Writes `content` to `path` atomically: a temporary file beside it, written whole and
/// fsync'ed, then renamed onto `path`. A reader, or a later run after a kill, sees the old
/// file or the new one, never part of one. Throws std::runtime_error naming the path and the
/// system's reason (disk full, file size limit, permission) on failure, leaving no temporary.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Checks, before a long computation, that `dir` can take about `bytes` more: throws
/// std::runtime_error naming the directory, the free space and the estimate when the
/// filesystem has less (statvfs; a quota or file size limit is met at the write instead).
void check_free_space(const std::filesystem::path& dir, double bytes, const std::string& what);

/// Shortest decimal text that reads back as exactly `v` (std::to_chars).
std::string format_double(double v);

}  // namespace vtol
