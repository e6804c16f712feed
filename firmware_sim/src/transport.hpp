// Byte transports for the simulator process: a pseudo-terminal (the device path is printed),
// stdin/stdout, or one loopback TCP client at a time. POSIX only; non-blocking I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace cvsfw {

class Transport {
 public:
  enum class Kind { Pty, Stdio, Tcp };
  // Opens the transport; returns false with a message in *err.
  bool open(Kind kind, int tcp_port, std::string* err);
  void close();
  // What to announce on stdout: "PTY /dev/pts/3", "TCP 127.0.0.1:5555", "STDIO".
  const std::string& announce() const { return announce_; }
  // Wait until readable or timeout (ns); accepts a pending TCP client.
  void wait(long long timeout_ns);
  // Non-blocking read/write; return bytes moved (0 if none). A closed TCP client is dropped.
  std::size_t read(std::uint8_t* buf, std::size_t cap);
  std::size_t write(const std::uint8_t* buf, std::size_t n);
  bool eof() const { return eof_; }  // stdin closed (stdio mode)

 private:
  void accept_client();
  void drop_client();
  Kind kind_ = Kind::Pty;
  int rfd_ = -1, wfd_ = -1;   // the data fds (pty master, stdin/stdout, TCP client)
  int slave_fd_ = -1;         // pty: our own handle on the slave so the master never sees EIO
  int listen_fd_ = -1;
  bool eof_ = false;
  std::string announce_;
};

}  // namespace cvsfw
