// Streams and files: `-` is stdin/stdout; outputs are written atomically.
#pragma once
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace fg {

// The whole content of a file, or of stdin when path is "-" or empty. Binary.
// Throws InputError("<path>: cannot open: <reason>") when the file cannot be read.
std::string read_all(const std::string& path);

// Display name for messages: "<stdin>" for "-" / empty, else the path.
std::string display_name(const std::string& path);

// Writes an output so that nothing partial is ever left behind. For a file path the body goes
// to a temporary file beside the target (same folder, so rename is atomic) which is renamed
// over the target only after `write` returned without throwing; on any exception the temporary
// is removed and the exception propagates. For "-" or empty, the body is buffered in memory and
// written to stdout only on success. Refuses (InputError) to overwrite any path in `inputs`
// (compared after resolving to canonical paths).
void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                  const std::vector<std::string>& inputs = {});

// Shortest text form of a double that reads back to the same value ("%.17g" fallback).
std::string format_double(double v);

}  // namespace fg
