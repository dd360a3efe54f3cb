#include "drumbeat/recorder/stream_endpoint.hpp"

#include "drumbeat/schema/error.hpp"

#include <charconv>
#include <sys/un.h>

namespace drumbeat::recorder {

namespace {

constexpr std::string_view kPubPrefix = "pub:";
/// What a stream spec may be (parse), and a plain address where a socket binds or connects
/// (check_address: drumbeat-record --listen, drumbeat-analyze live and serve).
constexpr std::string_view kAllowedSpec =
    "allowed: tcp://HOST:PORT or ipc:///PATH (lossless PUSH that connects), or "
    "pub:tcp://HOST:PORT, "
    "pub:tcp://HOST:* or pub:ipc:///PATH (best-effort PUB that binds)";
constexpr std::string_view kAllowedBind =
    "allowed: tcp://HOST:PORT, tcp://HOST:* (the system picks the port) or ipc:///PATH";
constexpr std::string_view kAllowedConnect = "allowed: tcp://HOST:PORT or ipc:///PATH";

[[noreturn]] void refuse(std::string_view what, std::string_view spec, std::string_view why,
                         std::string_view allowed) {
    throw ConfigError("", std::string(what) + " '" + std::string(spec) + "': " + std::string(why) +
                              "; " + std::string(allowed));
}

void check(std::string_view address, bool binds, std::string_view what, std::string_view allowed) {
    if (address.starts_with("ipc://")) {
        if (address.size() == 6) {
            refuse(what, address, "ipc:// needs a socket path", allowed);
        }
        // The path goes into sockaddr_un::sun_path with its terminating NUL (libzmq:
        // "File name too long").
        constexpr std::size_t kMaxPath = sizeof(sockaddr_un::sun_path) - 1;
        if (address.size() - 6 > kMaxPath) {
            refuse(what, address,
                   "the socket path has " + std::to_string(address.size() - 6) +
                       " bytes, more than a unix socket address holds (" +
                       std::to_string(kMaxPath) + "); choose a shorter path",
                   allowed);
        }
        return;
    }
    if (!address.starts_with("tcp://")) {
        refuse(what, address, "unknown transport", allowed);
    }
    const std::string_view rest = address.substr(6);
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0) {
        refuse(what, address, "tcp:// needs HOST:PORT", allowed);
    }
    const std::string_view port = rest.substr(colon + 1);
    if (port == "*") {
        if (!binds) {
            refuse(what, address, "port '*' is only allowed where the socket binds", allowed);
        }
        return;
    }
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc{} || end != port.data() + port.size() || value == 0 || value > 65535) {
        refuse(what, address, "port '" + std::string(port) + "' is not in 1..65535", allowed);
    }
}

} // namespace

void StreamEndpoint::check_address(std::string_view address, bool binds, std::string_view what) {
    check(address, binds, what, binds ? kAllowedBind : kAllowedConnect);
}

bool StreamEndpoint::is_local(std::string_view address) {
    if (address.starts_with("ipc://") || address.starts_with("inproc://")) {
        return true;
    }
    if (!address.starts_with("tcp://")) {
        return false;
    }
    const std::string_view rest = address.substr(6);
    if (rest.starts_with("[")) {
        const auto close = rest.find(']');
        return close != std::string_view::npos && rest.substr(1, close - 1) == "::1" &&
               rest.substr(close + 1).starts_with(":");
    }
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos) {
        return false;
    }
    const std::string_view host = rest.substr(0, colon);
    if (host == "localhost") {
        return true;
    }
    // 127.A.B.C with decimal octets (each 0..255).
    if (!host.starts_with("127.")) {
        return false;
    }
    int dots = 0;
    unsigned octet = 0;
    std::size_t digits = 0;
    for (const char c : host) {
        if (c == '.') {
            if (digits == 0) {
                return false;
            }
            ++dots;
            octet = 0;
            digits = 0;
        } else if (c >= '0' && c <= '9') {
            octet = octet * 10 + static_cast<unsigned>(c - '0');
            if (++digits > 3 || octet > 255) {
                return false;
            }
        } else {
            return false;
        }
    }
    return dots == 3 && digits > 0;
}

void StreamEndpoint::check_bind(std::string_view address, bool allow_remote,
                                std::string_view option) {
    if (allow_remote || is_local(address)) {
        return;
    }
    throw ConfigError(std::string(option),
                      "'" + std::string(address) +
                          "' is reachable from other machines; allowed: tcp://127.0.0.1:PORT, "
                          "tcp://localhost:PORT, tcp://[::1]:PORT, ipc://PATH — or pass "
                          "--allow-remote");
}

std::string StreamEndpoint::bind_address(std::string_view address) {
    constexpr std::string_view kLocalhost = "tcp://localhost:";
    if (address.starts_with(kLocalhost)) {
        return "tcp://127.0.0.1:" + std::string(address.substr(kLocalhost.size()));
    }
    return std::string(address);
}

StreamEndpoint StreamEndpoint::parse(std::string_view spec) {
    StreamEndpoint out;
    std::string_view address = spec;
    if (spec.starts_with(kPubPrefix)) {
        out.mode = StreamMode::pub_bind;
        address.remove_prefix(kPubPrefix.size());
    }
    check(address, out.mode == StreamMode::pub_bind, "stream endpoint", kAllowedSpec);
    out.address = std::string(address);
    return out;
}

std::string StreamEndpoint::to_string() const {
    return mode == StreamMode::pub_bind ? std::string(kPubPrefix) + address : address;
}

} // namespace drumbeat::recorder
