#include "drumbeat/recorder/stream_endpoint.hpp"

#include "drumbeat/schema/error.hpp"

#include <charconv>

namespace drumbeat::recorder {

namespace {

constexpr std::string_view kPubPrefix = "pub:";
constexpr std::string_view kAllowed =
    "allowed: tcp://HOST:PORT or ipc:///PATH (lossless PUSH that connects), or "
    "pub:tcp://HOST:PORT, "
    "pub:tcp://HOST:* or pub:ipc:///PATH (best-effort PUB that binds)";

[[noreturn]] void refuse(std::string_view what, std::string_view spec, std::string_view why) {
    throw ConfigError("", std::string(what) + " '" + std::string(spec) + "': " + std::string(why) +
                              "; " + std::string(kAllowed));
}

} // namespace

void StreamEndpoint::check_address(std::string_view address, bool binds, std::string_view what) {
    if (address.starts_with("ipc://")) {
        if (address.size() == 6) {
            refuse(what, address, "ipc:// needs a socket path");
        }
        return;
    }
    if (!address.starts_with("tcp://")) {
        refuse(what, address, "unknown transport");
    }
    const std::string_view rest = address.substr(6);
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0) {
        refuse(what, address, "tcp:// needs HOST:PORT");
    }
    const std::string_view port = rest.substr(colon + 1);
    if (port == "*") {
        if (!binds) {
            refuse(what, address, "port '*' is only allowed where the socket binds");
        }
        return;
    }
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc{} || end != port.data() + port.size() || value == 0 || value > 65535) {
        refuse(what, address, "port '" + std::string(port) + "' is not in 1..65535");
    }
}

StreamEndpoint StreamEndpoint::parse(std::string_view spec) {
    StreamEndpoint out;
    std::string_view address = spec;
    if (spec.starts_with(kPubPrefix)) {
        out.mode = StreamMode::pub_bind;
        address.remove_prefix(kPubPrefix.size());
    }
    check_address(address, out.mode == StreamMode::pub_bind, "stream endpoint");
    out.address = std::string(address);
    return out;
}

std::string StreamEndpoint::to_string() const {
    return mode == StreamMode::pub_bind ? std::string(kPubPrefix) + address : address;
}

} // namespace drumbeat::recorder
