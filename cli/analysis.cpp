#include "analysis.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <system_error>

#include "probe/document.h"
#include "probe/error.h"
#include "probe/exports_format.h"
#include "probe/probe_id.h"
#include "probe/stream.h"

namespace probe::cli {
namespace {

[[noreturn]] void unreadable(const std::string& path, int err) {
    throw Error(ErrorKind::Undecodable, "unreadable",
                "cannot read " + path + ": " + std::generic_category().message(err));
}

std::span<const std::uint8_t> asBytes(const FileBytes& s) {
    return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// One read(2) of up to `size` bytes into `into`, again when a signal interrupts it; its
// count (0 at the end). A failure throws with the system's reason.
std::size_t readSome(int fd, char* into, std::size_t size, const std::string& path) {
    for (;;) {
        const ssize_t n = ::read(fd, into, size);
        if (n >= 0) return std::size_t(n);
        if (errno != EINTR) unreadable(path, errno);
    }
}

// Everything `fd` holds from here on, named `name` in a refusal: one read of `size` bytes where
// that is the whole (a regular file's size), growing only when a small read past it finds more.
FileBytes readToEnd(int fd, std::size_t size, const std::string& name) {
    FileBytes bytes(size);
    std::size_t have = 0;
    for (;;) {
        if (have < bytes.size()) {
            const std::size_t n = readSome(fd, bytes.data() + have, bytes.size() - have, name);
            if (n == 0) break;
            have += n;
            continue;
        }
        char more[4096];
        const std::size_t n = readSome(fd, more, sizeof more, name);
        if (n == 0) break;
        bytes.resize(std::max<std::size_t>(bytes.size() * 2, 1 << 16));
        std::memcpy(bytes.data() + have, more, n);
        have += n;
    }
    bytes.resize(have);
    return bytes;
}

FileBytes readStdin() { return readToEnd(STDIN_FILENO, 0, "standard input"); }

}  // namespace

FileBytes readFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) unreadable(path, errno);
    const struct Closed {
        int fd;
        ~Closed() { ::close(fd); }
    } closed{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) unreadable(path, errno);
    if (S_ISDIR(st.st_mode)) unreadable(path, EISDIR);
    if (S_ISREG(st.st_mode)) {
        FileBytes mapped = FileBytes::mapped(fd, std::size_t(st.st_size));
        if (!mapped.empty()) return mapped;
    }
    return readToEnd(fd, S_ISREG(st.st_mode) ? std::size_t(st.st_size) : 0, path);
}

RequestParams paramsFor(const ProbeInput& input, RequestParams params, bool encodingGiven) {
    const std::string& f = input.files.empty() ? input.name : input.files[0];
    if (!encodingGiven && input.files.size() == 1 && f.size() > 6 &&
        f.compare(f.size() - 6, 6, ".float") == 0)
        params.probe.decode.raw = RawFloat::BigEndian;
    return params;
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
    const std::string temp = path + ".tmp";
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size()));
        if (!out) {
            std::remove(temp.c_str());
            throw Error(ErrorKind::Internal, "write_failed", "cannot write " + path);
        }
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        std::remove(temp.c_str());
        throw Error(ErrorKind::Internal, "write_failed", "cannot write " + path);
    }
}

Analysis analyze(const ProbeInput& input, const RequestParams& params) {
    Analysis a;
    const bool faces = input.files.size() == 6;
    // Large single images are opened by name (stream.h): their bytes are not held either, for
    // every option (sun=1 and model=auto read the rows they need again from the file). Only a
    // regular file is looked at first: a pipe's header, once read, would be gone.
    std::error_code ec;
    if (!faces && !input.fromStdin && std::filesystem::is_regular_file(input.files[0], ec) &&
        streamingPays(input.files[0], params.probe)) {
        StreamOptions so;
        so.probe = params.probe;
        a.result = analyzeProbeFile(input.files[0], so);
        a.id = probeIdOfFile(input.files[0]);
        return a;
    }
    if (input.fromStdin) {
        a.parts.push_back(readStdin());
    } else {
        for (const auto& f : input.files) a.parts.push_back(readFile(f));
    }
    if (faces) {
        const auto& b = a.parts;
        a.result = analyzeFaces({asBytes(b[0]), asBytes(b[1]), asBytes(b[2]), asBytes(b[3]),
                                 asBytes(b[4]), asBytes(b[5])},
                                params.probe);
    } else {
        a.result = analyzeProbe(asBytes(a.parts[0]), params.probe);
    }
    const std::vector<std::string_view> views(a.parts.begin(), a.parts.end());
    a.id = probeId(views);
    return a;
}

std::string output(const Analysis& a, const RequestParams& params, bool compact,
                   const std::string& inputName) {
    // One line: the input's name first, then the object's members.
    const auto withInput = [&](const nlohmann::json& object) {
        const std::string rest = object.dump();
        return "{\"input\":" + nlohmann::json(inputName).dump() + (rest.size() > 2 ? "," : "") +
               rest.substr(1) + "\n";
    };
    if (params.format == "json") {
        const nlohmann::json doc = probeDocument(a.result, a.id);
        return compact ? withInput(doc) : doc.dump(2) + "\n";
    }
    const ExportBody body = renderExport(a.result, a.id, params.format);
    if (!compact) return body.body;
    if (body.contentType.find("json") != std::string::npos)
        return withInput(nlohmann::json::parse(body.body));
    return withInput({{"format", params.format}, {"body", body.body}});
}

std::uint64_t memoryEstimate(const ProbeInput& input) {
    if (input.fromStdin) return std::uint64_t(1) << 28;
    std::uint64_t bytes = 0;
    for (const std::string& f : input.files) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(f, ec);
        if (!ec) bytes += size;
    }
    // The file, and its pixels decoded to float RGB (RLE and half-float files expand about
    // 3-6 times; a streamed large file holds one band instead).
    return bytes * 8 + (std::uint64_t(1) << 20);
}

}  // namespace probe::cli
