// One probe of probe-sh analysed: its bytes read (a file, six faces, or standard input), the
// library's analysis, and what probe-sh prints of it.
#pragma once

#include <string>
#include <vector>

#include "file_bytes.h"
#include "inputs.h"
#include "probe/params.h"
#include "probe/probe.h"

namespace probe::cli {

struct Analysis {
    ProbeResult result;
    std::string id;
    std::vector<FileBytes> parts;  // the file bytes, when read (not for a streamed file)
};

// The whole file, or probe::Error(Undecodable, "unreadable") with the system's reason (a
// missing file, no permission, a directory) instead of a C++ library's words.
FileBytes readFile(const std::string& path);

// `params` for `input`: a file ending in .float is Debevec's raw big-endian float unless the
// encoding was given.
RequestParams paramsFor(const ProbeInput& input, RequestParams params, bool encodingGiven);

// Writes `bytes` to a temporary file beside `path`, then renames it: never a half-written file.
// Throws probe::Error(Internal, "write_failed").
void writeFileAtomically(const std::string& path, std::string_view bytes);

// Analyses one probe with `params` (a large single file is projected while it decodes, in
// bounded memory). Throws probe::Error as the library does.
Analysis analyze(const ProbeInput& input, const RequestParams& params);

// What probe-sh prints for it: the document (pretty, or one line with `compact`, with the
// input's name as `input`) or the export of params.format. A text export (glsl) on one line is
// {"input", "format", "body"}.
std::string output(const Analysis& a, const RequestParams& params, bool compact,
                   const std::string& inputName = {});

// The bytes per probe that analysing `input` may hold at once (the file and its decoded
// pixels, estimated from the file size): what the batch's memory bound counts.
std::uint64_t memoryEstimate(const ProbeInput& input);

}  // namespace probe::cli
