// The payload of the pipeline traversal's shell queries (march.rgen and its hit and miss shaders).
#ifndef SM_SHELL_HIT_H
#define SM_SHELL_HIT_H

struct ShellHit {
    float t;       // out: the nearest accepted hit
    uint cluster;  // out: its instance custom index
    uint prim;     // out: its primitive index
    uint found;    // out: 1 when there is one
    uint only;     // in, for the any-hit shader: the cluster whose triangles count
};

#endif
