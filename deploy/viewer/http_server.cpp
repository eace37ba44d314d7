#include "deploy/viewer/http_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace vantage::view {
namespace {

constexpr std::size_t kMaxHead = 8192;
// Bytes a stream client may have pending before it is dropped (it reconnects to the newest state).
constexpr std::size_t kMaxPending = 4u << 20;
// The kernel's send buffer of a client socket (loopback autotuning would let it reach 4 MiB).
constexpr int kSendBuffer = 256 << 10;

const char* Reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 431:
      return "Request Header Fields Too Large";
    default:
      return "Error";
  }
}

std::string Head(int status, const std::string& type, std::size_t length) {
  std::ostringstream os;
  os << "HTTP/1.1 " << status << ' ' << Reason(status) << "\r\nContent-Type: " << type
     << "\r\nContent-Length: " << length
     << "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  return os.str();
}

}  // namespace

RequestLine ParseRequestLine(const std::string& head) {
  RequestLine r;
  const auto eol = head.find("\r\n");
  const std::string line = head.substr(0, eol);
  const auto sp1 = line.find(' ');
  if (sp1 == std::string::npos || sp1 == 0) return r;
  const auto sp2 = line.find(' ', sp1 + 1);
  if (sp2 == std::string::npos || line.compare(sp2 + 1, 5, "HTTP/") != 0) return r;
  std::string target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  if (target.empty() || target[0] != '/') return r;
  r.method = line.substr(0, sp1);
  const auto q = target.find('?');
  r.path = target.substr(0, q);
  if (q != std::string::npos) r.query = target.substr(q + 1);
  return r;
}

std::string SseFrame(const std::string& event, const std::string& data) {
  std::string out = "event: " + event + "\n";
  std::size_t from = 0;
  while (true) {
    const auto nl = data.find('\n', from);
    out += "data: " + data.substr(from, nl == std::string::npos ? std::string::npos : nl - from) +
           "\n";
    if (nl == std::string::npos) break;
    from = nl + 1;
  }
  return out + "\n";
}

struct HttpServer::Client {
  int fd = -1;
  std::string in;
  std::string out;
  bool streaming = false;
  bool closing = false;  ///< close once `out` is sent
  std::map<std::string, std::uint64_t> seen;
};

HttpServer::HttpServer(const std::string& address, int port, std::chrono::milliseconds period)
    : period_(period) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0)
    throw std::runtime_error(std::string("cannot open a socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (port < 0 || port > 65535 || ::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    ::close(listen_fd_);
    throw std::runtime_error("--bind " + address + " --port " + std::to_string(port) +
                             ": not an IPv4 address and port (0..65535)");
  }
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::listen(listen_fd_, 16) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd_);
    throw std::runtime_error("cannot listen on " + address + ":" + std::to_string(port) + ": " +
                             why);
  }
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  ::fcntl(listen_fd_, F_SETFL, O_NONBLOCK);
}

HttpServer::~HttpServer() {
  Stop();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void HttpServer::Route(const std::string& path, Handler handler) {
  routes_[path] = std::move(handler);
}

void HttpServer::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void HttpServer::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void HttpServer::Publish(const std::string& event, std::string json) {
  std::string frame = SseFrame(event, json);
  std::lock_guard<std::mutex> lock(mu_);
  Latest& l = latest_[event];
  l.frame = std::move(frame);
  ++l.version;
}

void HttpServer::Serve(Client& c) {
  const auto end = c.in.find("\r\n\r\n");
  if (end == std::string::npos) {
    if (c.in.size() > kMaxHead) {
      const std::string body = "request headers too large\n";
      c.out = Head(431, "text/plain", body.size()) + body;
      c.closing = true;
    }
    return;
  }
  const RequestLine r = ParseRequestLine(c.in);
  c.in.clear();
  Response resp;
  if (r.method.empty()) {
    resp = {400, "text/plain", "not an HTTP request\n"};
  } else if (r.method != "GET") {
    resp = {405, "text/plain", r.method + ": only GET\n"};
  } else if (r.path == stream_path_) {
    c.out =
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: "
        "no-store\r\nConnection: keep-alive\r\n\r\n"
        "retry: 1000\n\n";
    c.streaming = true;
    ++stream_clients_;
    return;
  } else if (auto it = routes_.find(r.path); it != routes_.end()) {
    resp = it->second(r);
  } else {
    resp = {404, "text/plain", r.path + ": not found\n"};
  }
  c.out = Head(resp.status, resp.content_type, resp.body.size()) + resp.body;
  c.closing = true;
}

void HttpServer::SendEvents(std::vector<Client>& clients) {
  std::lock_guard<std::mutex> lock(mu_);
  std::size_t total = 0;
  for (const Client& c : clients) total += c.out.size();
  for (Client& c : clients) {
    if (!c.streaming || c.closing) continue;
    const bool behind = !c.out.empty();  // what it was sent last time is not all out yet
    for (const auto& [event, l] : latest_) {
      std::uint64_t& seen = c.seen[event];
      if (seen == l.version) continue;
      // Not keeping up (its own backlog too long, or behind while all backlogs together are
      // over kMaxPendingTotal): dropped, and it reconnects to the newest state.
      if (c.out.size() + l.frame.size() > kMaxPending ||
          (behind && total + l.frame.size() > kMaxPendingTotal)) {
        total -= c.out.size();
        c.closing = true;
        c.out.clear();
        ++clients_dropped_;
        break;
      }
      total += l.frame.size();
      c.out += l.frame;
      seen = l.version;
      ++events_sent_;
    }
  }
}

void HttpServer::Loop() {
  std::vector<Client> clients;
  auto next_send = std::chrono::steady_clock::now();
  while (!stop_) {
    std::vector<pollfd> fds;
    fds.push_back({listen_fd_, POLLIN, 0});
    for (const Client& c : clients) {
      fds.push_back({c.fd, static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
    }
    const auto now = std::chrono::steady_clock::now();
    const auto wait =
        std::chrono::duration_cast<std::chrono::milliseconds>(next_send - now).count();
    ::poll(fds.data(), fds.size(),
           static_cast<int>(std::max<long long>(0, std::min<long long>(wait, 50))));
    if (fds[0].revents & POLLIN) {
      while (true) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) break;
        if (clients.size() >= kMaxClients) {  // answered at once, never kept
          static const std::string kBusy = [] {
            const std::string body =
                "the viewer serves " + std::to_string(kMaxClients) + " clients at most\n";
            return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain\r\n"
                   "Content-Length: " +
                   std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
          }();
          ++clients_refused_;  // before the answer: whoever reads it sees the count
          (void)::send(fd, kBusy.data(), kBusy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
          // Its request, read (8 KiB at most): closing on unread data would reset the answer.
          char sink[2048];
          for (int k = 0; k < 4 && ::recv(fd, sink, sizeof sink, MSG_DONTWAIT) > 0; ++k) {
          }
          ::close(fd);
          continue;
        }
        ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &kSendBuffer, sizeof kSendBuffer);
        Client c;
        c.fd = fd;
        clients.push_back(std::move(c));
      }
    }
    for (std::size_t i = 0; i < clients.size() && i + 1 < fds.size(); ++i) {
      Client& c = clients[i];
      const short ev = fds[i + 1].revents;
      if (ev & (POLLIN | POLLHUP | POLLERR)) {
        char buf[4096];
        const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
          c.closing = true;
          c.out.clear();
        } else if (n > 0 && !c.streaming) {
          c.in.append(buf, static_cast<std::size_t>(n));
          if (c.out.empty() && !c.closing) Serve(c);
        }
      }
    }
    if (std::chrono::steady_clock::now() >= next_send) {
      SendEvents(clients);
      next_send = std::chrono::steady_clock::now() + period_;
    }
    for (Client& c : clients) {
      while (!c.out.empty()) {
        const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n > 0) {
          c.out.erase(0, static_cast<std::size_t>(n));
        } else {
          if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
            c.closing = true;
            c.out.clear();
          }
          break;
        }
      }
    }
    std::size_t pending = 0;
    for (const Client& c : clients) pending += c.out.size();
    pending_bytes_ = pending;
    for (auto it = clients.begin(); it != clients.end();) {
      if (it->closing && it->out.empty()) {
        if (it->streaming) --stream_clients_;
        ::close(it->fd);
        it = clients.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (Client& c : clients) ::close(c.fd);
}

}  // namespace vantage::view
