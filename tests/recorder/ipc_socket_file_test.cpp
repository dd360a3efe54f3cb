// The socket files of ipc:// binds (docs/RECORDER_STREAMS.md "ipc socket files"): each binder
// (StreamReceiver pull_bind, StreamSink pub:, ReplySocket) removes the file it bound when it
// closes, and never removes or replaces a path it did not create. libzmq 4.3 by itself leaves
// its socket file behind and unlinks whatever was at the path before the bind.
#include "drumbeat/recorder/reply_socket.hpp"
#include "drumbeat/schema/error.hpp"
#include "stream_test_support.hpp"
#include "test_paths.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

using namespace drumbeat;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

bool is_socket_file(const fs::path& p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0 && S_ISSOCK(st.st_mode);
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// A unix socket file nobody listens on (what a killed process leaves): bound, then closed.
void make_stale_socket(const fs::path& p) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    REQUIRE(fd >= 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    REQUIRE(p.string().size() < sizeof(a.sun_path));
    std::memcpy(a.sun_path, p.c_str(), p.string().size());
    const int rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
    ::close(fd);
    REQUIRE(rc == 0);
    REQUIRE(is_socket_file(p));
}

/// The three binders, each as "bind `endpoint`, then let go of it" (close, or the destructor).
struct Binder {
    const char* name;
    std::function<std::shared_ptr<void>(const std::string&)> bind;
};

std::vector<Binder> binders() {
    return {
        {"StreamReceiver pull_bind",
         [](const std::string& ep) {
             return std::make_shared<recorder::StreamReceiver>(
                 recorder::StreamReceiverOptions{.endpoint = ep});
         }},
        {"StreamSink pub:",
         [](const std::string& ep) {
             return std::make_shared<recorder::StreamSink>("pub:" + ep,
                                                           recorder::StreamSinkOptions{});
         }},
        {"ReplySocket",
         [](const std::string& ep) { return std::make_shared<recorder::ReplySocket>(ep, 1024); }},
    };
}

} // namespace

TEST_CASE("Every ipc binder removes the socket file it bound when it goes", "[integration]") {
    const auto dir = test::fresh_temp_dir("ipc-file-removed");
    for (const auto& b : binders()) {
        INFO(b.name);
        const fs::path path = dir / "bound.ipc";
        auto socket = b.bind(test::ipc_endpoint(dir, "bound.ipc"));
        CHECK(is_socket_file(path));
        socket.reset();
        CHECK_FALSE(fs::exists(fs::symlink_status(path)));
    }
    // A relative path: the file is found again from the working directory of the bind.
    const fs::path cwd = fs::current_path();
    fs::current_path(dir);
    {
        recorder::StreamReceiver rx({.endpoint = "ipc://relative.ipc"});
        CHECK(is_socket_file(dir / "relative.ipc"));
        fs::current_path(cwd);
        rx.close();
    }
    fs::current_path(cwd);
    CHECK_FALSE(fs::exists(dir / "relative.ipc"));
}

TEST_CASE("StreamReceiver::close and StreamSink::end_run remove the socket file at once",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("ipc-file-close");
    recorder::StreamReceiver rx({.endpoint = test::ipc_endpoint(dir, "rx.ipc")});
    rx.close();
    CHECK_FALSE(fs::exists(dir / "rx.ipc")); // the object still lives

    recorder::StreamSink pub("pub:" + test::ipc_endpoint(dir, "pub.ipc"), {});
    pub.begin_run(test::stream_meta(7, 4));
    CHECK(is_socket_file(dir / "pub.ipc"));
    pub.end_run({});
    CHECK_FALSE(fs::exists(dir / "pub.ipc"));

    recorder::StreamSink cut("pub:" + test::ipc_endpoint(dir, "cut.ipc"), {});
    cut.close(); // the way out before std::_Exit
    CHECK_FALSE(fs::exists(dir / "cut.ipc"));
    CHECK_THROWS_AS(cut.begin_run(test::stream_meta(7, 4)), InternalError);
}

TEST_CASE("An ipc binder refuses a path that holds a file, a folder or a link, and keeps it",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("ipc-file-foreign");
    const fs::path file = dir / "notes.txt";
    std::ofstream(file) << "not a socket\n";
    fs::create_directory(dir / "folder");
    fs::create_symlink(file, dir / "link");
    for (const auto& b : binders()) {
        INFO(b.name);
        CHECK_THROWS_AS(b.bind("ipc://" + file.string()), IoError);
        CHECK_THROWS_WITH(b.bind("ipc://" + file.string()),
                          Catch::Contains(file.string() + " exists and is a regular file, not a "
                                                          "socket; it is never replaced"));
        CHECK_THROWS_WITH(b.bind(test::ipc_endpoint(dir, "folder")),
                          Catch::Contains("is a folder, not a socket"));
        CHECK_THROWS_WITH(b.bind(test::ipc_endpoint(dir, "link")),
                          Catch::Contains("is a symbolic link, not a socket"));
        CHECK(slurp(file) == "not a socket\n");
        CHECK(fs::is_directory(dir / "folder"));
        CHECK(fs::is_symlink(dir / "link"));
    }
}

TEST_CASE("An ipc socket some process listens on is refused, a stale one is replaced",
          "[integration]") {
    const auto dir = test::fresh_temp_dir("ipc-file-in-use");
    const std::string ep = test::ipc_endpoint(dir, "busy.ipc");
    recorder::StreamReceiver first({.endpoint = ep});
    for (const auto& b : binders()) {
        INFO(b.name);
        CHECK_THROWS_WITH(b.bind(ep),
                          Catch::Contains("a process is already listening on " +
                                          (dir / "busy.ipc").string() + " (address in use)"));
    }
    // The first still owns the address: what is sent there reaches it.
    {
        const schema::RunMeta meta = test::stream_meta(11, 4);
        schema::WireEncoder enc(schema::RunId::from_hex(meta.run_id));
        test::RawSender tx(ep);
        tx.send(enc.hello(meta));
        const auto m = first.receive(10s);
        REQUIRE(m);
        CHECK(m->type() == schema::WireType::hello);
    }
    first.close();
    CHECK_FALSE(fs::exists(dir / "busy.ipc"));

    for (const auto& b : binders()) {
        INFO(b.name);
        make_stale_socket(dir / "stale.ipc");
        auto socket = b.bind(test::ipc_endpoint(dir, "stale.ipc"));
        CHECK(is_socket_file(dir / "stale.ipc"));
        socket.reset();
        CHECK_FALSE(fs::exists(dir / "stale.ipc"));
    }
}

TEST_CASE("A socket file that took the path after the bind is left alone", "[integration]") {
    const auto dir = test::fresh_temp_dir("ipc-file-replaced");
    const fs::path path = dir / "moved.ipc";
    for (const auto& b : binders()) {
        INFO(b.name);
        auto socket = b.bind("ipc://" + path.string());
        REQUIRE(fs::remove(path));
        make_stale_socket(path); // another one's socket now, not the bound one
        socket.reset();
        CHECK(is_socket_file(path));
        fs::remove(path);
        // And a plain file put there instead.
        socket = b.bind("ipc://" + path.string());
        REQUIRE(fs::remove(path));
        std::ofstream(path) << "mine\n";
        socket.reset();
        CHECK(slurp(path) == "mine\n");
        fs::remove(path);
    }
}

TEST_CASE("An ipc bind in a missing folder or with a path too long says so", "[integration]") {
    const auto dir = test::fresh_temp_dir("ipc-file-bad-path");
    for (const auto& b : binders()) {
        INFO(b.name);
        CHECK_THROWS_WITH(
            b.bind(test::ipc_endpoint(dir / "missing", "x.ipc")),
            Catch::Contains("the folder " + (dir / "missing").string() + " does not exist"));
        std::ofstream(dir / "plain") << "x";
        CHECK_THROWS_WITH(b.bind(test::ipc_endpoint(dir / "plain", "x.ipc")),
                          Catch::Contains((dir / "plain").string() + " is not a folder"));
    }
    // sockaddr_un holds 108 bytes with the terminating NUL: a path of 107 binds, 108 does not.
    const std::string base = (dir / "").string();
    REQUIRE(base.size() < 100);
    const std::string longest = base + std::string(107 - base.size(), 'p');
    const std::string over = longest + "q";
    CHECK_NOTHROW(recorder::StreamReceiver({.endpoint = "ipc://" + longest}));
    CHECK_FALSE(fs::exists(longest));
    const std::string why = "the socket path has 108 bytes, more than a unix socket address "
                            "holds (107)";
    CHECK_THROWS_WITH(recorder::StreamReceiver({.endpoint = "ipc://" + over}),
                      Catch::Contains(why));
    CHECK_THROWS_WITH(recorder::StreamSink("pub:ipc://" + over), Catch::Contains(why));
    CHECK_THROWS_WITH(recorder::StreamSink("ipc://" + over), Catch::Contains(why)); // connects
    CHECK_THROWS_AS(recorder::StreamEndpoint::check_address("ipc://" + over, true, "--listen"),
                    ConfigError);
}
