f
part
         1
coordinates
 0.00000e+00
 1.00000e+00
 2.00000e+00
 3.00000e+00
