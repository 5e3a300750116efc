#pragma once
// Files: every output is written to a temporary name in the same directory, fsync'ed and
// renamed into place, so a reader (or a later run after a kill) never sees half a file;
// and numbers are written in a form that reads back exactly.
#include <filesystem>
#include <string>
#include <vector>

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

// ---- Manifests: which files a command wrote into its output directory -----------------
// Each command keeps OUT/.vtolverify-<command>.files, one path relative to OUT a line, of
// the files it wrote there. write_file_atomic records every path it writes (process-wide,
// thread-safe) between start_output_record() and commit_manifest(), which a command calls
// once its outputs are all written. commit_manifest removes the files that the previous
// manifest of the same command (and of each command in `supersedes`) lists and this run did
// not write, then writes the new manifest. It never removes a path no manifest lists, one
// that leaves OUT (absolute, or with ".."), or anything but a regular file; a directory
// emptied by the removal (e.g. figures/) is removed too, up to OUT.

/// Starts recording the paths written_by write_file_atomic (clears the record).
void start_output_record();
/// Adds `path` to the record (for files written otherwise, e.g. renamed into place).
void record_output(const std::filesystem::path& path);
/// The paths recorded since start_output_record(), in order of writing.
std::vector<std::filesystem::path> recorded_outputs();

/// OUT/.vtolverify-<command>.files.
std::filesystem::path manifest_path(const std::filesystem::path& out, const std::string& command);
/// The relative paths of a manifest; empty when there is none.
std::vector<std::string> read_manifest(const std::filesystem::path& out, const std::string& command);

/// Writes the manifest of `command` in `out` listing the recorded outputs inside `out` and
/// `extra` (paths relative to `out` that this run keeps without rewriting them, listed when
/// they exist), after removing the stale files (above). `supersedes`: commands whose outputs
/// this one invalidates (simulate supersedes plot); their manifests are removed with their
/// files. Returns the relative paths removed. Throws std::runtime_error when the manifest
/// cannot be written.
std::vector<std::string> commit_manifest(const std::filesystem::path& out, const std::string& command,
                                         const std::vector<std::string>& extra = {},
                                         const std::vector<std::string>& supersedes = {});

/// Shortest decimal text that reads back as exactly `v` (std::to_chars).
std::string format_double(double v);

}  // namespace vtol
