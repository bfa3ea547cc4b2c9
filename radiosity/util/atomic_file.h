// radiosity/util/atomic_file.h — all-or-nothing file output.
//
// Every beamrad writer (meshes, images, reports) goes through
// WriteFileAtomically, so that a crash, a full disk or a failing writer never
// leaves a truncated file under the requested name: either the old file (or no
// file) is there, or the complete new one.
//
// Protocol: the temporary file is created next to the destination (same
// directory, hence same file system, so rename(2) is atomic), named
//   <dir>/<stem>.tmp-<pid>-<counter><extension>
// e.g. "out/office.tmp-4242-0.vtp". The extension is kept because some
// libraries (OpenMesh, stb) choose the format from the file name. After the
// callback returns, the file is fsync'ed, renamed over the destination and the
// directory is fsync'ed. If the destination already exists, its permission
// bits are carried over to the new file.
//
// Errors: the temporary file is created before the callback runs, so an
// unwritable or missing directory is reported as std::runtime_error
// "cannot write '<path>': <strerror>" without calling the callback. Any
// exception thrown by the callback propagates unchanged after the temporary
// file is removed; the destination is then left untouched.
#pragma once

#include <functional>
#include <string>

namespace beamrad {

/// Calls write(temp_path), which must write the complete file at temp_path (it
/// exists, empty, when write is called; truncating or replacing it is fine),
/// then atomically moves it to `path`. See the file comment for the details.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write);

/// Writes `contents` (bytes, no newline translation) to `path` atomically.
void WriteStringAtomically(const std::string& path, const std::string& contents);

/// Creates the folders above `path` that do not exist yet (`-o out/a/x.vtp`
/// makes out/a/, as a user expects); nothing when the path has no folder.
/// WriteFileAtomically itself never creates folders: the commands call this
/// for the outputs a user names. Throws std::runtime_error
/// "cannot create the folder of '<path>': <reason>".
void CreateParentDirectories(const std::string& path);

}  // namespace beamrad
