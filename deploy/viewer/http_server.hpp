// The viewer's web server: a few fixed pages and one server-sent-events stream, on one thread,
// with POSIX sockets.
//
// Why not Debian's cpp-httplib (libcpp-httplib-dev 0.11.4), measured: it serves each connection
// on a thread of a fixed pool (max(8, cores - 1): 8 here), and an event stream (a chunked
// content provider) holds its thread for as long as the page is open. A probe serving one SSE
// stream to 12 pages that read it (a 40-line program against the Debian package, 2026-12-25):
// 8 streams opened and 4 pages got nothing for as long as those 8 stayed. A pool as large as
// the clients would be 64 threads, each blocked in a write on a stalled client for its write
// time-out, with no bound on what a slow client holds. One poll loop with per-client and total
// backlog bounds (below) serves 64 clients in 31 MiB at most (Http.StalledClientsAreCapped…).
//
// The mission side never waits for a browser. Publish(event, json) only replaces the latest
// value of that event under a mutex; the server thread sends each stream client the events whose
// value changed, at most every `period` (10 Hz by default), with non-blocking writes. A client
// that does not keep up (its socket buffer full for a whole event) is dropped, and it reconnects
// (EventSource does that by itself) to the newest state. Requests are read up to 8 KiB of
// headers; anything else than GET of a known path is answered 404 / 405 and closed.
// Bounded whatever the clients do: kMaxClients connections (one more is answered 503 and
// closed), each stream client's backlog at most 4 MiB, all backlogs together kMaxPendingTotal
// (a client still behind when they are over it is dropped; one keeping up gets its next frames
// regardless), and each socket's kernel send buffer 256 KiB. 100 stalled clients held 421 MB
// before these caps.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vantage::view {

struct Response {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

/// The request line's method and path, or an empty method when `head` is not a request line.
struct RequestLine {
  std::string method;
  std::string path;   ///< without the query
  std::string query;  ///< after '?', may be empty
};
RequestLine ParseRequestLine(const std::string& head);

/// One server-sent event as it goes on the wire ("event: NAME\ndata: …\n\n", one data line per
/// line of `data`).
std::string SseFrame(const std::string& event, const std::string& data);

class HttpServer {
 public:
  using Handler = std::function<Response(const RequestLine&)>;
  /// Connections served at once.
  static constexpr std::size_t kMaxClients = 64;
  /// Bytes pending for all clients together before a client that is behind is dropped.
  static constexpr std::size_t kMaxPendingTotal = 32u << 20;

  /// Binds `address:port` (port 0: any free one; see port()). Throws std::runtime_error naming
  /// the address when it cannot.
  HttpServer(const std::string& address, int port,
             std::chrono::milliseconds period = std::chrono::milliseconds(100));
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// GET `path` answers handler(request). Register before Start().
  void Route(const std::string& path, Handler handler);
  /// GET `path` is the event stream.
  void EventStream(const std::string& path) { stream_path_ = path; }
  void Start();
  void Stop();

  /// The newest value of `event`: stream clients get it at their next send (at most one per
  /// event and period; a value replaced in between is never sent).
  void Publish(const std::string& event, std::string json);

  int port() const { return port_; }
  std::uint64_t events_sent() const { return events_sent_.load(); }
  std::uint64_t clients_dropped() const { return clients_dropped_.load(); }
  int stream_clients() const { return stream_clients_.load(); }
  /// Connections answered 503 because kMaxClients were open.
  std::uint64_t clients_refused() const { return clients_refused_.load(); }
  /// Bytes pending for all clients, as of the server's last pass.
  std::size_t pending_bytes() const { return pending_bytes_.load(); }

 private:
  struct Client;
  void Loop();
  void Serve(Client& c);
  void SendEvents(std::vector<Client>& clients);

  int listen_fd_ = -1;
  int port_ = 0;
  std::chrono::milliseconds period_;
  std::map<std::string, Handler> routes_;
  std::string stream_path_ = "/events";
  std::mutex mu_;
  struct Latest {
    std::string frame;
    std::uint64_t version = 0;
  };
  std::map<std::string, Latest> latest_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> events_sent_{0};
  std::atomic<std::uint64_t> clients_dropped_{0};
  std::atomic<int> stream_clients_{0};
  std::atomic<std::uint64_t> clients_refused_{0};
  std::atomic<std::size_t> pending_bytes_{0};
  std::thread thread_;
};

}  // namespace vantage::view
