#version 460
#extension GL_GOOGLE_include_directive : require
// Compiles the headers shared with C++ as GLSL, calling each function once.
#include "shaders/shared/elements.h"

layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Io { uint ids[]; };

void main() {
    uint K[4] = uint[4](ids[0], ids[1], ids[2], ids[3]);
    uint v[8];
    uint ok = 0u;
    TetRecord t = TetRecord(ids[4]);
    PyrRecord p = PyrRecord(ids[4], uint[2](ids[5], ids[6]), ids[7]);
    WedRecord w = WedRecord(uint[2](ids[4], ids[5]), uint[2](ids[6], ids[7]));
    HexRecord h = HexRecord(uint[8](ids[0], ids[1], ids[2], ids[3], ids[4], ids[5], ids[6], ids[7]));
    if (sm_tet_vertices(t, K, 3u, v)) ok |= 1u;
    if (sm_pyr_vertices(p, K, 4u, v)) ok |= 2u;
    if (sm_wed_vertices(w, K, 4u, v)) ok |= 4u;
    sm_hex_vertices(h, v);
    uint E[4];
    uint n = sm_entry_face(sm_element_type(ids[8]), sm_element_index(ids[8]) % 6u, v, E);
    ShellTriangle a = ShellTriangle(uint[3](ids[0], ids[1], ids[2]), sm_encode_element(SM_HEX, ids[3]));
    sm_shell_quad(a, a, K);
    ids[9] = ok + n + sm_quad_split(K) + E[0] + SM_FACE_COUNT[sm_element_type(a.element)];
}
