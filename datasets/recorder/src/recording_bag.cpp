#include "recorder/recording_bag.h"

#include <cmath>

#include "geometry/errors.h"
#include "perception/dataset.h"
#include "recorder/bag_writer.h"

namespace cellplan::recorder {

void writeRecordingBag(const std::filesystem::path& recording, const std::filesystem::path& bag, BagDepth depth) {
  const perception::Dataset d = perception::openDataset(recording);
  if (!d.posed() || !d.camera)
    throw geometry::InputError(recording.string() + ": a bag needs a camera pose in WAIST for every frame");
  const perception::CameraIntrinsics& k = d.camera->intrinsics;
  BagWriter writer(bag, {k.width, k.height, k.fx, k.fy, k.cx, k.cy},
                   d.joint_states ? d.joint_states->names : std::vector<std::string>{}, depth);
  for (const perception::DepthFrame& f : d.frames) {
    const geometry::Image<std::uint16_t> image = perception::readDepthImage(f.file);
    if (image.width != k.width || image.height != k.height)
      throw geometry::InputError(f.file.string() + ": the image's size is not the camera's");
    BagFrame frame{f.timestamp, *f.camera_pose, std::vector<float>(image.pixels.size()), {}};
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
      const double metres = image.pixels[i] / k.depth_scale;
      const bool in_range = image.pixels[i] > 0 && metres >= k.depth_min && metres <= k.depth_max;
      frame.depth[i] = in_range ? static_cast<float>(metres) : 0.0f;
    }
    if (d.joint_states) frame.joint_positions = d.joint_states->samples.at(f.joint_state.value()).positions;
    writer.addFrame(frame);
  }
  writer.commit();
}

}  // namespace cellplan::recorder
