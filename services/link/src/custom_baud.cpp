// Baud rates termios has no B constant for (CRSF's 420000, 416666) through termios2's BOTHER.
// Its own file: <asm/termbits.h> redefines what <termios.h> declares.
#include <asm/ioctls.h>
#include <asm/termbits.h>

#include <cerrno>

extern "C" int ioctl(int fd, unsigned long request, ...);

namespace aeroact::link::detail {

int set_custom_baud(int fd, int baud) {
  termios2 t{};
  if (ioctl(fd, TCGETS2, &t) != 0) return errno;
  t.c_cflag &= ~CBAUD;
  t.c_cflag |= BOTHER;
  t.c_ispeed = static_cast<speed_t>(baud);
  t.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &t) != 0) return errno;
  return 0;
}

}  // namespace aeroact::link::detail
