#include "probe/sha256.h"

// OpenSSL's SHA256_Init/Update/Final: deprecated by OpenSSL 3 in favour of EVP, but still its
// own assembly (SHA extensions where the CPU has them, ~1.7 GB/s here) without EVP's first-use
// cost: loading openssl.cnf and the default provider, then fetching the digest, ~1-2 ms of a
// process's first hash, more than probe-sh spends on a small probe. The digest is the same.
#define OPENSSL_SUPPRESS_DEPRECATED
#include <openssl/sha.h>

#include <fstream>
#include <memory>
#include <vector>

#include "probe/error.h"

namespace probe {
namespace {

[[noreturn]] void digestFailed() { throw Error(ErrorKind::Internal, "internal", "SHA-256 failed"); }

void begin(SHA256_CTX& ctx) {
    if (SHA256_Init(&ctx) != 1) digestFailed();
}

void digestUpdate(SHA256_CTX& ctx, const void* data, std::size_t size) {
    if (size > 0 && SHA256_Update(&ctx, data, size) != 1) digestFailed();
}

// Two lower-case hex digits per byte, high nibble first.
std::string hex(const unsigned char* bytes, unsigned int length) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string out;
    out.reserve(2 * std::size_t(length));
    for (unsigned int i = 0; i < length; ++i) {
        out += kDigits[bytes[i] >> 4];
        out += kDigits[bytes[i] & 15];
    }
    return out;
}

std::string finish(SHA256_CTX& ctx) {
    unsigned char digest[SHA256_DIGEST_LENGTH];
    if (SHA256_Final(digest, &ctx) != 1) digestFailed();
    return hex(digest, SHA256_DIGEST_LENGTH);
}

}  // namespace

struct Sha256::Context {
    SHA256_CTX digest;
    Context() { begin(digest); }
};

Sha256::Sha256() : context_(std::make_unique<Context>()) {}
Sha256::~Sha256() = default;
Sha256::Sha256(Sha256&&) noexcept = default;
Sha256& Sha256::operator=(Sha256&&) noexcept = default;

void Sha256::update(std::string_view bytes) {
    digestUpdate(context_->digest, bytes.data(), bytes.size());
}

std::string Sha256::hex() {
    std::string out = finish(context_->digest);
    begin(context_->digest);
    return out;
}

std::string sha256Hex(std::string_view bytes) {
    return sha256Hex(std::span<const std::string_view>(&bytes, 1));
}

std::string sha256Hex(std::span<const std::string_view> parts) {
    SHA256_CTX ctx;
    begin(ctx);
    for (std::string_view part : parts) digestUpdate(ctx, part.data(), part.size());
    return finish(ctx);
}

std::string sha256HexOfFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::Undecodable, "unreadable", "cannot read " + path);
    SHA256_CTX ctx;
    begin(ctx);
    std::vector<char> block(std::size_t(1) << 20);
    while (in) {
        in.read(block.data(), std::streamsize(block.size()));
        const std::streamsize n = in.gcount();
        if (n > 0) digestUpdate(ctx, block.data(), std::size_t(n));
    }
    if (in.bad()) throw Error(ErrorKind::Undecodable, "unreadable", "cannot read " + path);
    return finish(ctx);
}

}  // namespace probe
