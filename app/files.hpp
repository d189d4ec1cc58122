// Atomic file output: content goes to a temporary name, is flushed to disk, then renamed,
// so an interrupted run leaves only complete files.
#pragma once
#include <string>

namespace app {

void write_atomic(const std::string& path, const std::string& content);
// Creates dir (and parents) and checks it is writable; throws with a clear message.
void ensure_writable_dir(const std::string& dir);
// Replaces directory `dst` by the fully written directory `tmp` (rename).
void replace_dir(const std::string& tmp, const std::string& dst);

}  // namespace app
