one tetrahedron
the fuzzer seed
node id off
element id off
part
         1
tet
coordinates
         4
 0.00000e+00
 1.00000e+00
 0.00000e+00
 0.00000e+00
 0.00000e+00
 0.00000e+00
 1.00000e+00
 0.00000e+00
 0.00000e+00
 0.00000e+00
 0.00000e+00
 1.00000e+00
tetra4
         1
         1         2         3         4
