# Warning flags as an INTERFACE target, linked by every hdrcast target.
add_library(hdrcast_warnings INTERFACE)
target_compile_options(hdrcast_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
