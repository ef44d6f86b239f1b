// tinyobjloader's implementation, compiled with the fuzzer's instrumentation and the
// sanitizers (see CMakeLists.txt), in place of Debian's uninstrumented libtinyobjloader.so.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wall"
#pragma clang diagnostic ignored "-Wextra"
#endif
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
