// The flash light that reaches a texel after one reflection off the rest of the object: in a
// concavity (an ear, an eye socket) it is a sizeable part of what a flash photo records, and a
// fit that ignored it would put it into the diffuse albedo.
#pragma once

#include <vector>

#include "relume/image.h"
#include "relume/mesh.h"
#include "relume/separation.h"
#include "relume/texel_samples.h"

namespace relume {

// The most rays FlashInterreflection (per texel) and FlashReflection (per sample) are asked
// for, and the narrowest lobe: the fit's options and the bake, which reads them back from the
// fit's record, hold them to the same ranges.
inline constexpr int kMaxInterreflectionRays = 1024;
inline constexpr int kMaxReflectionRays = 256;
inline constexpr float kMinReflectionLobeAlpha = 0.01f;

// For every observation of `samples` (in its order), the irradiance at the texel from the
// flash of that observation's photo reflected once, diffusely, off the mesh (RGB: it takes the
// colour of the surface it came off). `rays` cosine-distributed rays per texel find the
// surface around it, whose radiance towards the texel is albedo/pi times its own flash
// irradiance (with an Embree shadow ray to the flash). `albedo` is at atlas resolution.
std::vector<glm::vec3> FlashInterreflection(const TexelAtlas& atlas, const SampleStack& samples,
                                            const Mesh& mesh,
                                            const std::vector<PhotoGeometry>& photos,
                                            double flash_intensity, const Image& albedo, int rays);

// For every observation, the radiance of the rest of the object, lit by that photo's flash,
// seen in the texel's specular reflection: the mean over `rays` directions drawn from a GGX
// lobe of width `lobe_alpha` about the view's mirror direction, weighted as VNDF sampling asks.
// Multiplied by F0 it is what a glossy surface in a concavity shows of the walls around it.
std::vector<glm::vec3> FlashReflection(const TexelAtlas& atlas, const SampleStack& samples,
                                       const Mesh& mesh, const std::vector<PhotoGeometry>& photos,
                                       double flash_intensity, const Image& albedo, int rays,
                                       float lobe_alpha);

}  // namespace relume
