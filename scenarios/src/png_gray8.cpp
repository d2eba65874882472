#include "png_gray8.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>

#include "posecast/scenarios/atomic_file.h"

namespace posecast {
namespace internal {
namespace {

// libpng reports errors through a callback that must not return: keep the message and jump
// back to the setjmp in Encode
struct ErrorState {
  char message[256] = {0};
  std::jmp_buf jump;
};

void OnError(png_structp png, png_const_charp message) {
  auto* state = static_cast<ErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", message);
  std::longjmp(state->jump, 1);
}

void OnWarning(png_structp, png_const_charp) {}

// only trivially destructible objects live between setjmp and a possible longjmp
bool Encode(std::FILE* file, int width, int height, png_bytep* rows, ErrorState* state) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, OnError, OnWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(state->jump)) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  // fixed settings and no time chunk, so identical labels give identical bytes
  png_set_compression_level(png, 6);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

Status WritePngGray8(const std::string& path, int width, int height,
                     const std::vector<uint8_t>& pixels) {
  if (width <= 0 || height <= 0 ||
      pixels.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
    return InvalidArgumentError(path + ": " + std::to_string(pixels.size()) +
                                " label pixels do not fill a " + std::to_string(width) + " x " +
                                std::to_string(height) + " image");
  }
  std::vector<png_bytep> rows(height);
  for (int r = 0; r < height; ++r) {
    rows[r] = const_cast<png_bytep>(pixels.data() + static_cast<size_t>(r) * width);
  }
  AtomicFile file(path);
  POSECAST_RETURN_IF_ERROR(file.Open());
  ErrorState state;
  if (!Encode(file.file(), width, height, rows.data(), &state)) {
    return InternalError(
        path + ": libpng failed: " + (state.message[0] ? state.message : "out of memory"));
  }
  return file.Commit();
}

}  // namespace internal
}  // namespace posecast
