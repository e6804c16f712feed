#include "transport.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

namespace cvsfw {

namespace {
bool set_nonblock(int fd) {
  const int fl = fcntl(fd, F_GETFL, 0);
  return fl >= 0 && fcntl(fd, F_SETFL, fl | O_NONBLOCK) == 0;
}
bool set_raw(int fd) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);
  cfsetispeed(&t, B115200);
  cfsetospeed(&t, B115200);
  return tcsetattr(fd, TCSANOW, &t) == 0;
}
}  // namespace

bool Transport::open(Kind kind, int tcp_port, std::string* err) {
  kind_ = kind;
  if (kind == Kind::Pty) {
    const int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
      *err = std::string("cannot open a pseudo-terminal: ") + std::strerror(errno);
      return false;
    }
    const char* name = ptsname(m);
    if (!name) { *err = "ptsname failed"; return false; }
    announce_ = std::string("PTY ") + name;
    slave_fd_ = ::open(name, O_RDWR | O_NOCTTY);
    if (slave_fd_ < 0 || !set_raw(slave_fd_)) {
      *err = std::string("cannot configure ") + name + ": " + std::strerror(errno);
      return false;
    }
    set_raw(m);
    set_nonblock(m);
    rfd_ = wfd_ = m;
    return true;
  }
  if (kind == Kind::Stdio) {
    rfd_ = STDIN_FILENO;
    wfd_ = STDOUT_FILENO;
    if (isatty(rfd_)) set_raw(rfd_);
    set_nonblock(rfd_);
    set_nonblock(wfd_);
    announce_ = "STDIO";
    return true;
  }
  listen_fd_ = socket(AF_INET, SOCK_STREAM, 0);
  if (listen_fd_ < 0) { *err = std::strerror(errno); return false; }
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(std::uint16_t(tcp_port));
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(listen_fd_, 1) != 0) {
    *err = "cannot listen on 127.0.0.1:" + std::to_string(tcp_port) + ": " + std::strerror(errno);
    return false;
  }
  socklen_t len = sizeof a;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  set_nonblock(listen_fd_);
  announce_ = "TCP 127.0.0.1:" + std::to_string(ntohs(a.sin_port));
  return true;
}

void Transport::close() {
  if (kind_ == Kind::Stdio) { rfd_ = wfd_ = -1; return; }
  if (rfd_ >= 0) ::close(rfd_);
  if (slave_fd_ >= 0) ::close(slave_fd_);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  rfd_ = wfd_ = slave_fd_ = listen_fd_ = -1;
}

void Transport::accept_client() {
  const int c = accept(listen_fd_, nullptr, nullptr);
  if (c < 0) return;
  const int one = 1;
  setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  set_nonblock(c);
  rfd_ = wfd_ = c;
}

void Transport::drop_client() {
  if (rfd_ >= 0) ::close(rfd_);
  rfd_ = wfd_ = -1;
}

void Transport::wait(long long timeout_ns) {
  if (timeout_ns < 0) timeout_ns = 0;
  pollfd p{};
  if (kind_ == Kind::Tcp && rfd_ < 0) p.fd = listen_fd_;
  else p.fd = eof_ ? -1 : rfd_;
  p.events = POLLIN;
  const timespec ts{time_t(timeout_ns / 1000000000LL), long(timeout_ns % 1000000000LL)};
  ppoll(&p, 1, &ts, nullptr);
  if (kind_ == Kind::Tcp && rfd_ < 0 && (p.revents & POLLIN)) accept_client();
}

std::size_t Transport::read(std::uint8_t* buf, std::size_t cap) {
  if (rfd_ < 0 || eof_ || cap == 0) return 0;
  const ssize_t n = ::read(rfd_, buf, cap);
  if (n > 0) return std::size_t(n);
  if (n == 0) {
    if (kind_ == Kind::Tcp) drop_client();
    else if (kind_ == Kind::Stdio) eof_ = true;
  } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && kind_ == Kind::Tcp) {
    drop_client();
  }
  return 0;
}

std::size_t Transport::write(const std::uint8_t* buf, std::size_t n) {
  if (wfd_ < 0 || n == 0) return 0;
  const ssize_t w = ::write(wfd_, buf, n);
  if (w > 0) return std::size_t(w);
  if (w < 0 && errno == EPIPE && kind_ == Kind::Tcp) drop_client();
  return 0;
}

}  // namespace cvsfw
