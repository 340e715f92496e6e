// Writing result files without ever losing a good one: every module that
// writes a file a user keeps goes through here.
#pragma once

#include <filesystem>
#include <string_view>

namespace lookat::base {

/// \brief Writes content to path through a temporary file in the same folder
/// and a rename, so path holds either its old content or all of the new.
/// Throws std::runtime_error naming the problem when path exists and force is
/// false, or when the folder is missing or not writable, or the disk is full.
void write_file_atomically(const std::filesystem::path& path, std::string_view content, bool force);

/// \brief The one check before a command replaces a result: throws
/// std::runtime_error "<path> already exists; pass --force to <remedy>" when
/// path exists and force is false.
void refuse_to_overwrite(const std::filesystem::path& path, bool force, std::string_view remedy = "overwrite it");

}  // namespace lookat::base
