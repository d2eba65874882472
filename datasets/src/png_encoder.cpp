#include "posecast/datasets/png_encoder.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>

#include "posecast/core/atomic_file.h"

namespace posecast {
namespace {

// libpng reports errors through a callback that must not return: it records the message and
// jumps back to the setjmp in Encode()
struct PngErrorState {
  char message[256] = {0};
  std::jmp_buf jump;
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", message);
  std::longjmp(state->jump, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

void AppendBytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}

void NoFlush(png_structp) {}

int LibpngFilters(PngFilters f) {
  switch (f) {
    case PngFilters::kNone: return PNG_FILTER_NONE;
    case PngFilters::kUp: return PNG_FILTER_UP;
    case PngFilters::kPaeth: return PNG_FILTER_PAETH;
    case PngFilters::kAll: break;
  }
  return PNG_ALL_FILTERS;
}

Status CheckSize(int width, int height, size_t values, size_t per_pixel = 1) {
  if (width <= 0 || height <= 0 || width > (1 << 20) || height > (1 << 20)) {
    return InvalidArgumentError("PNG encoder: image size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (values != static_cast<size_t>(width) * height * per_pixel) {
    return InvalidArgumentError("PNG encoder: expected " +
                                std::to_string(static_cast<size_t>(width) * height * per_pixel) +
                                " values for a " + std::to_string(width) + "x" +
                                std::to_string(height) + " image, got " + std::to_string(values));
  }
  return Status::Ok();
}

}  // namespace

const char* PngFiltersName(PngFilters filters) {
  switch (filters) {
    case PngFilters::kNone: return "none";
    case PngFilters::kUp: return "up";
    case PngFilters::kPaeth: return "paeth";
    case PngFilters::kAll: break;
  }
  return "all";
}

StatusOr<PngEncoder> PngEncoder::Create(const PngEncodeOptions& options) {
  if (options.level < 0 || options.level > 9) {
    return InvalidArgumentError("PNG encoder: 'level' must be in [0, 9], got " +
                                std::to_string(options.level));
  }
  return PngEncoder(options);
}

Status PngEncoder::EncodeGray16(int width, int height, const std::vector<uint16_t>& pixels) {
  POSECAST_RETURN_IF_ERROR(CheckSize(width, height, pixels.size()));
  // PNG samples are big-endian whatever the host
  scratch_.resize(2 * pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    scratch_[2 * i] = static_cast<uint8_t>(pixels[i] >> 8);
    scratch_[2 * i + 1] = static_cast<uint8_t>(pixels[i] & 0xff);
  }
  return Encode(width, height, 16, PNG_COLOR_TYPE_GRAY, scratch_.data(),
                2 * static_cast<size_t>(width));
}

Status PngEncoder::EncodeGray8(int width, int height, const std::vector<uint8_t>& pixels) {
  POSECAST_RETURN_IF_ERROR(CheckSize(width, height, pixels.size()));
  return Encode(width, height, 8, PNG_COLOR_TYPE_GRAY, pixels.data(), static_cast<size_t>(width));
}

Status PngEncoder::EncodeRgb8(int width, int height, const std::vector<uint8_t>& rgb) {
  POSECAST_RETURN_IF_ERROR(CheckSize(width, height, rgb.size(), 3));
  return Encode(width, height, 8, PNG_COLOR_TYPE_RGB, rgb.data(), 3 * static_cast<size_t>(width));
}

// Only trivially destructible locals live between setjmp and a possible longjmp; the buffers
// are members, sized before libpng is called.
Status PngEncoder::Encode(int width, int height, int bit_depth, int colour_type,
                          const uint8_t* rows, size_t rowbytes) {
  row_pointers_.resize(height);
  for (int r = 0; r < height; ++r) row_pointers_[r] = const_cast<uint8_t*>(rows) + r * rowbytes;
  out_.clear();
  PngErrorState state;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return InternalError("PNG encoder: libpng could not allocate a writer");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return InternalError("PNG encoder: libpng could not allocate a header");
  }
  if (setjmp(state.jump)) {
    png_destroy_write_struct(&png, &info);
    return InternalError(std::string("PNG encoder: ") + state.message);
  }
  png_set_write_fn(png, &out_, AppendBytes, NoFlush);
  png_set_compression_level(png, options_.level);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, LibpngFilters(options_.filters));
  png_set_IHDR(png, info, width, height, bit_depth, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, row_pointers_.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return Status::Ok();
}

Status PngEncoder::WriteFile(const std::string& path) const {
  AtomicFile file(path);
  POSECAST_RETURN_IF_ERROR(file.Open());
  POSECAST_RETURN_IF_ERROR(file.Write(out_.data(), out_.size()));
  return file.Commit();
}

}  // namespace posecast
