// `shellmarch render`: one headless frame, on one rank or, under mpirun, on N.
#pragma once

#include "renderer/frame.h"
#include "renderer/mesh/dataset.h"
#include "renderer/traversal.h"

#include <optional>

namespace sm {

struct RenderOptions {
    std::string path;
    LoadOptions load;
    std::string field;              // default: the first field
    int timestep = 0;
    std::string timesteps;          // a:b[:step]: one frame per timestep, to --out with a %d
    bool no_prefetch = false;       // --timesteps: read each step only when it is shown
    std::optional<int> orbit;       // N frames, the camera turning 360/N degrees about the look-at point
    std::string size = "512x512";
    std::optional<std::string> camera;  // ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy; default frames the bounds
    std::string tf;                 // ParaView colour-map JSON
    std::string tf_range;           // lo,hi
    std::optional<double> dt;             // default: bounds diagonal / 500
    std::optional<double> unit_distance;  // default: the average cell size
    std::string background = "0,0,0";
    std::string fragments = "fixed:8:merge";
    std::string shading = "none";             // or phong: lit by the field's gradient (one rank)
    std::string phong = "0.3,0.7,0.2,10";     // ambient,diffuse,specular,shininess
    std::string light = "headlight";          // or x,y,z toward a directional light, or point:x,y,z
    bool shadows = false;                     // volumetric shadows from the light (one rank)
    int ao = 0;                               // ambient occlusion's rays per sample; 0: none (one rank)
    std::optional<double> ao_radius;          // their length, world units; default a 20th of the bounds' diagonal
    std::optional<double> shadow_step;        // shadow and occlusion rays' sample spacing, in dt; default 1
    std::string out, out_raw, stats;
    std::string session;            // a viewer's session file: camera, field, timestep, TF, settings
    std::string compositor = "deep";  // or "single": one fragment per rank and pixel, as IceT
    std::string error_heatmap;        // PNG of the per-pixel L2 difference between the two compositors
    std::string heatmap;              // folder for per-rank and combined fragment-count images
    bool reference = false;         // the CPU reference marcher instead of the GPU
    Traversal traversal = Traversal::Auto;
    Sampler sampler = Sampler::March;
    std::string device;             // --device: an index or part of a name; "" chooses (device_choice.h)
    bool quiet = false;
};

// headlight, x,y,z toward a directional light, or point:x,y,z, a point light's position (world
// units), into s's light; throws InputError naming `what`, leaving s as it was.
void parse_light(const std::string& text, Shading& s, const std::string& what);

class MpiJob;

int run_render(const RenderOptions& options, const MpiJob& job);

}  // namespace sm
