# CMake toolchain file: NI Linux Real-Time x86_64 (cRIO-903x/904x/905x, PXI, sbRIO x86 models).
# One parameter, the sysroot of NI's cross-compile toolchain (the "x64" GNU toolchain for NI
# Linux Real-Time, unpacked anywhere), e.g.
#   cmake -S src/rig_rt -B build_crio -DRIG_RT_STANDALONE=ON \
#     -DCMAKE_TOOLCHAIN_FILE=src/rig_rt/cmake/nilrt-x86_64.cmake \
#     -DNILRT_SYSROOT=/opt/nilrt/sysroots/core2-64-nilrt-linux \
#     -DNIFPGA_DIR=/path/to/FPGA_Interface_C_API -DNIFPGA_BITFILE_HEADER=/path/to/NiFpga_RigIo.h
# The compilers are looked for as x86_64-nilrt-linux-g++ next to the sysroot
# (<sysroot>/../x86_64-pc-linux-gnu/usr/bin/x86_64-nilrt-linux/) or on PATH; set
# NILRT_TOOLCHAIN_BIN to their directory otherwise.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(NILRT_TRIPLE x86_64-nilrt-linux)
include(${CMAKE_CURRENT_LIST_DIR}/nilrt-common.cmake)
