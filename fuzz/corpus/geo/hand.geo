LSMGeometry 1.2
BoundingBox -1 -2 -3 4 5 6
PeriodicBoundaries 0 0 0
Dimensions 3D
BeginParticles
Simple
4
0.5 0.25 -1 0.5 10 -1
1.5 0.25 -1 0.5 20 -1
  1 1.25e0 -1   0.25 7 2  

3 3 3 1e-3 30 0
EndParticles
BeginConnect
3
20 10 0
7 10 1
30 20 0
EndConnect
