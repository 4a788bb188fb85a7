# SPICE kernels without CSPICE (not packaged in Debian; docs/spice.md): DAF files (binary and
# transfer format), text kernels, time systems, SPK ephemerides. Depends on core only.
celestim_add_library(
  NAME spice
  SRCS daf.cpp
       ck.cpp
       ephemeris.cpp
       frames.cpp
       kernel_geometry.cpp
       kernel_set.cpp
       sclk.cpp
       spk.cpp
       text_kernel.cpp
       time.cpp
  PUBLIC_LINK_LIBS celestim::core Eigen3::Eigen)
