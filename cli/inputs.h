// What probe-sh's arguments name: files, directories (their images, sorted by name; a folder
// of six faces px nx py ny pz nz is one probe), or `-` (the probe's bytes on standard input),
// as the list of probes to analyse.
#pragma once

#include <string>
#include <vector>

namespace probe::cli {

struct ProbeInput {
    std::string name;                // what the output calls it: the path, or "-"
    std::vector<std::string> files;  // one image, or six faces px nx py ny pz nz
    bool fromStdin = false;
};

struct ExpandedInputs {
    std::vector<ProbeInput> probes;
    // One probe named directly (a file, `-`, or six faces with --layout faces): the output is
    // its document alone, as before batches. Several, or a directory: one line per probe.
    bool batch = false;
};

// `faces`: --layout faces (the six arguments, or each directory of six faces, are one probe).
// Throws InputError (the usage errors: nothing to read, a directory without images, six faces
// expected).
ExpandedInputs expandInputs(const std::vector<std::string>& args, bool faces);

struct InputError {
    std::string message;
};

// Whether a file name has the extension of an image probe-sh reads.
bool isImageName(const std::string& name);

}  // namespace probe::cli
