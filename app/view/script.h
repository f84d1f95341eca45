// `view --script FILE`: UI actions, one per line, run in order while the window stays live, so
// that tests and demos drive the viewer the way a person would. '#' starts a comment.
//
//   wait-frame                 until a full-resolution frame of everything asked so far is shown
//   wait-orbit SECONDS         until the camera moves by real mouse input (an error after SECONDS)
//   orbit YAW PITCH            degrees, as a left drag turns the camera
//   spin DEG_PER_S SECONDS     keeps turning the camera, as a long steady drag would
//   pan RIGHT UP               fractions of the view's height, as a right drag moves it
//   zoom FACTOR                > 1 moves closer, as the wheel does
//   reset-view
//   field NAME
//   timestep K
//   play on|off                at the rate of `rate`
//   rate STEPS_PER_SECOND
//   preset NAME                a colour-map preset over the current range (quote-free; the rest of the line)
//   opacity-point X A          adds an opacity point at data value X with opacity A
//   opacity-scale S
//   range LO HI                the transfer function's data range
//   compositor deep|single
//   heatmap on|off
//   reduce on|off              render at reduced resolution while anything moves (default on)
//   shading none|phong / shadows on|off / light headlight|x,y,z|point:x,y,z
//   ao N / ao-radius R / shadow-step F   as render's options of those names (one rank only)
//   screenshot PATH            the last full-resolution frame over the background, as render --out writes it
//   capture PATH               the window, UI included
//   save-session PATH
//   load-session PATH
//   export-tf PATH / import-tf PATH   ParaView colour-map JSON
//   sleep SECONDS
//   quit                       as Escape does
#pragma once

#include <string>
#include <vector>

namespace sm {

struct ScriptAction {
    std::string verb;
    std::vector<std::string> words;  // the arguments; `preset` keeps the rest of its line as one
    double number(size_t i) const;   // words[i], already checked to be a number
    int line = 0;                    // in the file, for messages
};

// Every line checked now, before the mesh loads. Throws InputError naming the file and line.
std::vector<ScriptAction> read_script(const std::string& path);

}  // namespace sm
