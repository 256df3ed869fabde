// The request framing rules of RFC 9112 that a server checks, as a table: a request as a
// client sends it, followed on the same connection by a pipelined `GET /healthz`, and what the
// server must do. A bad request is answered with its status and Connection: close, and the
// pipelined request after it is never served; a good one is answered and so is the request
// after it. Shared by the test through the real server and the one through the in-process
// path fuzz-http drives.
#pragma once

#include <string>
#include <vector>

namespace probe::test {

struct FramingCase {
    const char* name;
    std::string request;
    int status;         // of the answer to `request`
    bool closes;        // answered with Connection: close, and nothing after it is served
};

inline const std::string kPipelinedHealthz = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";

inline std::vector<FramingCase> framingCases() {
    const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
    const std::string post = "POST /healthz HTTP/1.1\r\nHost: x\r\n";
    return {
        // Answered, and the connection carries the next request.
        {"plain", get + "\r\n", 200, false},
        {"one_empty_line_before_the_request_line", "\r\n" + get + "\r\n", 200, false},
        {"same_content_length_twice", get + "Content-Length: 3\r\nContent-Length: 3\r\n\r\nabc",
         200, false},
        {"chunked", get + "Transfer-Encoding: chunked\r\n\r\n3\r\nabc\r\n0\r\n\r\n", 200, false},
        {"chunked_any_case_with_extension_and_trailer",
         get + "Transfer-Encoding: Chunked\r\n\r\n3 ;ext=\"v\"\r\nabc\r\n0\r\nX-Sum: 1\r\n\r\n",
         200, false},
        {"http10_without_host", "GET /healthz HTTP/1.0\r\n\r\n", 200, true},
        {"http10_keep_alive_is_closed",
         "GET /healthz HTTP/1.0\r\nConnection: keep-alive\r\n\r\n", 200, true},
        {"connection_close", get + "Connection: close\r\n\r\n", 200, true},
        // Both framings: the request's end is in doubt (6.1, 6.3): a smuggled request follows.
        {"content_length_and_chunked",
         post + "Content-Length: 5\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n", 400, true},
        {"chunked_and_content_length",
         post + "Transfer-Encoding: chunked\r\nContent-Length: 5\r\n\r\n0\r\n\r\n", 400, true},
        {"content_length_and_chunked_split_over_lines",
         post + "Transfer-Encoding: gzip\r\nContent-Length: 0\r\nTransfer-Encoding: chunked\r\n"
                "\r\n0\r\n\r\n",
         400, true},
        // Content-Length (6.3, 8.6).
        {"two_different_content_lengths", post + "Content-Length: 1\r\nContent-Length: 2\r\n\r\nab",
         400, true},
        {"content_length_list", post + "Content-Length: 1, 1\r\n\r\na", 400, true},
        {"content_length_not_a_number", post + "Content-Length: abc\r\n\r\n", 400, true},
        {"content_length_signed", post + "Content-Length: +1\r\n\r\na", 400, true},
        {"content_length_negative", post + "Content-Length: -1\r\n\r\n", 400, true},
        {"content_length_empty", post + "Content-Length:\r\n\r\n", 400, true},
        // Transfer-Encoding (6.1, 7).
        {"chunked_not_final", post + "Transfer-Encoding: chunked, gzip\r\n\r\n0\r\n\r\n", 400,
         true},
        {"only_another_coding", post + "Transfer-Encoding: gzip\r\n\r\n", 400, true},
        {"identity", post + "Transfer-Encoding: identity\r\n\r\n", 400, true},
        {"chunked_twice", post + "Transfer-Encoding: chunked, chunked\r\n\r\n0\r\n\r\n", 400, true},
        {"empty_transfer_encoding", post + "Transfer-Encoding: \r\n\r\n", 400, true},
        {"unknown_coding_before_chunked",
         post + "Transfer-Encoding: gzip, chunked\r\n\r\n0\r\n\r\n", 501, true},
        {"chunked_in_http10",
         "POST /healthz HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n", 400, true},
        // Chunks (7.1).
        {"chunk_size_not_hex", post + "Transfer-Encoding: chunked\r\n\r\nzz\r\n\r\n", 400, true},
        {"chunk_size_0x", post + "Transfer-Encoding: chunked\r\n\r\n0x3\r\nabc\r\n0\r\n\r\n", 400,
         true},
        {"chunk_size_leading_space",
         post + "Transfer-Encoding: chunked\r\n\r\n 3\r\nabc\r\n0\r\n\r\n", 400, true},
        {"chunk_size_inner_space",
         post + "Transfer-Encoding: chunked\r\n\r\n1 0\r\n0123456789abcdef\r\n0\r\n\r\n", 400,
         true},
        {"chunk_size_missing", post + "Transfer-Encoding: chunked\r\n\r\n\r\n", 400, true},
        {"chunk_size_bare_cr", post + "Transfer-Encoding: chunked\r\n\r\n3\rX\nabc\r\n0\r\n\r\n",
         400, true},
        {"chunk_size_bare_lf", post + "Transfer-Encoding: chunked\r\n\r\n3\nabc\r\n0\r\n\r\n",
         400, true},
        {"chunk_data_longer_than_its_size",
         post + "Transfer-Encoding: chunked\r\n\r\n3\r\nabcd\r\n0\r\n\r\n", 400, true},
        {"chunk_data_end_two_crs", post + "Transfer-Encoding: chunked\r\n\r\n3\r\nabc\r\r\n0\r\n\r\n",
         400, true},
        {"trailer_without_colon", post + "Transfer-Encoding: chunked\r\n\r\n0\r\nBad\r\n\r\n", 400,
         true},
        // Field lines (5.1, 5.2) and bare CR (2.2).
        {"bare_lf_line_ends", "GET /healthz HTTP/1.1\nHost: x\n\n", 400, true},
        {"bare_lf_after_a_field", get + "X-A: 1\n\r\n", 400, true},
        {"field_without_colon", get + "NoColonHere\r\n\r\n", 400, true},
        {"space_before_colon", post + "Content-Length : 5\r\n\r\nhello", 400, true},
        {"tab_before_colon", get + "X-A\t: 1\r\n\r\n", 400, true},
        {"empty_field_name", get + ": value\r\n\r\n", 400, true},
        {"obs_fold", get + "X-A: 1\r\n  continued\r\n\r\n", 400, true},
        {"whitespace_before_the_first_field", "GET /healthz HTTP/1.1\r\n Host: x\r\n\r\n", 400,
         true},
        {"bare_cr_in_a_field_value", get + "X-A: a\rb\r\n\r\n", 400, true},
        {"nul_in_a_field_value", get + std::string("X-A: a\0b\r\n\r\n", 12), 400, true},
        {"control_in_a_field_name", get + "X\x01" "A: 1\r\n\r\n", 400, true},
        // The request line (3) and Host (3.2).
        {"http09_request_line", "GET /\r\n", 400, true},
        {"two_empty_lines_before_the_request_line", "\r\n\r\n" + get + "\r\n", 400, true},
        {"double_space", "GET  /healthz HTTP/1.1\r\nHost: x\r\n\r\n", 400, true},
        {"tab_as_separator", "GET\t/healthz HTTP/1.1\r\nHost: x\r\n\r\n", 400, true},
        {"trailing_space", "GET /healthz HTTP/1.1 \r\nHost: x\r\n\r\n", 400, true},
        {"lower_case_version", "GET /healthz http/1.1\r\nHost: x\r\n\r\n", 400, true},
        {"version_without_minor", "GET /healthz HTTP/1\r\nHost: x\r\n\r\n", 400, true},
        {"bare_cr_in_the_request_line", "GET /healthz\rHTTP/1.1\r\nHost: x\r\n\r\n", 400, true},
        {"control_in_the_target", "GET /heal\x7fthz HTTP/1.1\r\nHost: x\r\n\r\n", 400, true},
        {"method_not_a_token", "GE(T /healthz HTTP/1.1\r\nHost: x\r\n\r\n", 400, true},
        {"http2_version", "GET /healthz HTTP/2.0\r\nHost: x\r\n\r\n", 505, true},
        {"http11_without_host", "GET /healthz HTTP/1.1\r\n\r\n", 400, true},
        {"two_hosts", get + "Host: y\r\n\r\n", 400, true},
        {"host_with_a_space", "GET /healthz HTTP/1.1\r\nHost: a b\r\n\r\n", 400, true},
        {"host_with_a_slash", "GET /healthz HTTP/1.1\r\nHost: a/b\r\n\r\n", 400, true},
    };
}

}  // namespace probe::test
