// Initialising a ResNet encoder of the refiner from the trained coarse-LoFTR ResNet-FPN
// (../shared/models/coarse-loftr/coarse_loftr.safetensors, MegaDepth), whose backbone has
// torchvision's BasicBlock layout with narrower widths (conv1 1->8, layer1..4 of 8/16/32/32
// channels, 2 blocks each) against ResNet-18/34's 64/64/128/256/512.
//
// Mapping, for each LoFTR tensor backbone.{conv1,bn1,layerL.B.*} with B in {0, 1} (the FPN's
// layer*_outconv* have no counterpart and are left out):
// - two copies ("streams"), one for image a and one for image b: LoFTR's out-channel o of stream
//   s is our out-channel s * out_loftr + o, its in-channel i of stream s our in-channel
//   s * in_loftr + i (block diagonal); every other weight into those mapped out-channels is zero,
//   so that they compute LoFTR's features of each image separately.
// - conv1's single grayscale input channel maps onto the image_channels channels of image a
//   (stream 0: input channels [0, c)) and of image b (stream 1: [c, 2c)), each weight / c (the
//   grayscale taken as the mean of the channels); the extra inputs (depth, flow, time) get 0.
// - BatchNorm weight, bias, running mean and variance are copied for both streams.
// The other channels and blocks (ResNet-34's blocks 2+) keep their random initialisation. Not
// reproduced: ResNet's max-pool after conv1 (LoFTR has none), so layer1 on sees a 2x coarser grid.
#pragma once

#include <string>

#include "stage2/model/encoders.h"

namespace matchloc::stage2 {

// InputError(path, ...) when the file is unusable or a tensor does not fit.
void init_encoder_from_loftr(Encoder& encoder, const std::string& path, int64_t image_channels);

}  // namespace matchloc::stage2
