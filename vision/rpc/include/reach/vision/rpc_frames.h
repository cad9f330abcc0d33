#pragma once
// Camera replies of reach-server as vision frames: the one place where the wire's camera
// (intrinsics, pose, raw or PNG pixels) becomes the vision layer's CameraView and Frame.
// For the gRPC clients (the data set recorder, the trainer's environment); the vision layer
// itself knows no gRPC.
#include "reach/v1/reach.pb.h"
#include "reach/vision/frame.h"

namespace reach::vision {

// Throws std::runtime_error when the reply lacks a pose or its camera is not valid.
CameraView viewOf(const v1::CameraResponse& response);
// Raw RGB8 or PNG; reuses out's buffer. Throws std::runtime_error for pixels that do not
// match the reported size or a PNG that does not decode.
void frameOf(const v1::CameraResponse& response, Frame& out);

}  // namespace reach::vision
