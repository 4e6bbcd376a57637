// tinygltf's implementation, compiled here (the second route of Debian's README.Debian) instead of linked
// from libtinygltf.so: that library brings the shared libstdc++, which the `unfold` CLI links statically
// to start faster (client/CMakeLists.txt). Only its data-URI decoder is used, so its image decoding and
// encoding (stb) stay out.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
