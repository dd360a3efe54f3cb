#pragma once
/// @file stream_endpoint.hpp
/// Stream endpoint specs, as given to `drumbeat-sim --stream SPEC` and `drumbeat-record
/// --forward SPEC` (docs/RECORDER_STREAMS.md "Streams"):
///
///   ENDPOINT        lossless: a PUSH socket that CONNECTS to ENDPOINT (the receiver, e.g.
///                   `drumbeat-record --listen ENDPOINT`, binds a PULL there). Blocks at the
///                   high-water mark (backpressure); nothing is dropped.
///   pub:ENDPOINT    best effort: a PUB socket that BINDS ENDPOINT; live viewers connect with SUB.
///                   Never blocks; a slow or late subscriber misses messages and counts the gap
///                   from the sequence numbers.
///
/// ENDPOINT is a ZeroMQ address with transport tcp:// (tcp://HOST:PORT; a PUB may bind
/// tcp://HOST:* for a port chosen by the system) or ipc:// (ipc:///path/to/socket).
#include <string>
#include <string_view>

namespace drumbeat::recorder {

enum class StreamMode {
    push_connect, ///< lossless PUSH that connects (the default, no prefix)
    pub_bind,     ///< best-effort PUB that binds ("pub:" prefix)
};

struct StreamEndpoint {
    StreamMode mode = StreamMode::push_connect;
    std::string address; ///< the ZeroMQ address without the mode prefix

    /// Parses a spec. Throws ConfigError (empty pointer) naming the spec and what is allowed when
    /// the prefix, transport or address is not one of the forms above (a tcp:// address needs
    /// HOST:PORT with PORT 1..65535, or '*' where the socket binds; ipc:// needs a path of at
    /// most 107 bytes, the most a unix socket address holds).
    [[nodiscard]] static StreamEndpoint parse(std::string_view spec);

    /// Checks a plain ZeroMQ address (no prefix) for a socket that binds (`binds` true: '*' port
    /// allowed) or connects. Throws ConfigError as parse() does, `what` naming the option, with
    /// the plain address forms as the allowed ones (not the stream spec forms).
    static void check_address(std::string_view address, bool binds, std::string_view what);

    /// True for an address only this machine can reach: ipc://, inproc://, tcp://127.A.B.C:PORT
    /// (decimal octets), tcp://localhost:PORT and tcp://[::1]:PORT (PORT may be '*').
    [[nodiscard]] static bool is_local(std::string_view address);

    /// The one rule of every socket drumbeat binds (drumbeat-record --listen and --forward,
    /// drumbeat-sim --stream pub:, drumbeat-analyze live --listen and serve --bind): loopback and
    /// ipc by default; an address reachable from other machines (tcp://0.0.0.0, tcp://*, an
    /// interface name or address) only with `allow_remote`. Throws ConfigError with pointer
    /// `option` naming the address and what is allowed.
    static void check_bind(std::string_view address, bool allow_remote, std::string_view option);

    /// The address to hand to ZeroMQ's bind: tcp://localhost:PORT becomes tcp://127.0.0.1:PORT
    /// (ZeroMQ binds interface names and addresses, not host names: "No such device"); every
    /// other address is returned as it is.
    [[nodiscard]] static std::string bind_address(std::string_view address);

    /// The spec again ("pub:" + address for PUB).
    [[nodiscard]] std::string to_string() const;
};

} // namespace drumbeat::recorder
