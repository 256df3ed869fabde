#include "probe/sha256.h"

#include <openssl/evp.h>

#include <fstream>
#include <memory>
#include <vector>

#include "probe/error.h"

namespace probe {
namespace {

using DigestContext = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

[[noreturn]] void digestFailed() { throw Error(ErrorKind::Internal, "internal", "SHA-256 failed"); }

DigestContext begin() {
    DigestContext ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
    if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1) digestFailed();
    return ctx;
}

void digestUpdate(EVP_MD_CTX* ctx, const void* data, std::size_t size) {
    if (size > 0 && EVP_DigestUpdate(ctx, data, size) != 1) digestFailed();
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

std::string finish(EVP_MD_CTX* ctx) {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    if (EVP_DigestFinal_ex(ctx, digest, &length) != 1) digestFailed();
    return hex(digest, length);
}

}  // namespace

struct Sha256::Context {
    DigestContext digest = begin();
};

Sha256::Sha256() : context_(std::make_unique<Context>()) {}
Sha256::~Sha256() = default;
Sha256::Sha256(Sha256&&) noexcept = default;
Sha256& Sha256::operator=(Sha256&&) noexcept = default;

void Sha256::update(std::string_view bytes) {
    digestUpdate(context_->digest.get(), bytes.data(), bytes.size());
}

std::string Sha256::hex() {
    std::string out = finish(context_->digest.get());
    if (EVP_DigestInit_ex(context_->digest.get(), EVP_sha256(), nullptr) != 1) digestFailed();
    return out;
}

std::string sha256Hex(std::string_view bytes) {
    return sha256Hex(std::span<const std::string_view>(&bytes, 1));
}

std::string sha256Hex(std::span<const std::string_view> parts) {
    DigestContext ctx = begin();
    for (std::string_view part : parts) digestUpdate(ctx.get(), part.data(), part.size());
    return finish(ctx.get());
}

std::string sha256HexOfFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::Undecodable, "unreadable", "cannot read " + path);
    DigestContext ctx = begin();
    std::vector<char> block(std::size_t(1) << 20);
    while (in) {
        in.read(block.data(), std::streamsize(block.size()));
        const std::streamsize n = in.gcount();
        if (n > 0) digestUpdate(ctx.get(), block.data(), std::size_t(n));
    }
    if (in.bad()) throw Error(ErrorKind::Undecodable, "unreadable", "cannot read " + path);
    return finish(ctx.get());
}

}  // namespace probe
