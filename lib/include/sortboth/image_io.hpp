#pragma once
// EXR and PNG reading and writing through OpenImageIO. Writes are atomic: the file is
// written under a temporary name in the target folder and renamed into place, so a
// reader (or an interrupted run) never sees a partial image.
#include <filesystem>
#include <vector>

#include "sortboth/image.hpp"

namespace sb {

/// Options of writeImage.
struct ImageWriteOptions {
  /// EXR only: also write the depth plane as a float channel "Z" when the image has one.
  bool includeDepth = true;
};

/// Writes .exr (half RGBA, premultiplied, optional float Z) or .png (8-bit RGBA, straight
/// alpha as PNG requires). Throws sb::Error(Io or InvalidArgument); leaves no file on error.
void writeImage(const std::filesystem::path& path, const Image& image, const ImageWriteOptions& options = {});

/// Writes the image's depth plane alone as a one-channel float EXR ("Z").
void writeDepthImage(const std::filesystem::path& path, const Image& image);

/// Reads .exr into RGBA16F (with depth if a Z channel exists) or .png into RGBA8
/// (premultiplied). Throws sb::Error(Io) naming the file.
Image readImage(const std::filesystem::path& path);

/// Removes the hidden temporaries that interrupted atomic writes of these files left
/// beside them (a process killed while writing); returns how many. Finished files are
/// never touched.
size_t removeUnfinishedWrites(const std::vector<std::filesystem::path>& files);

}  // namespace sb
