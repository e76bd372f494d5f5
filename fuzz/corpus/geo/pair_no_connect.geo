LSMGeometry 1.2
BoundingBox 0 0 0 1 1 1
PeriodicBoundaries 0 0 0
Dimensions 3D
BeginParticles
Simple
2
0.25 0.5 0.5 0.25 0 0
0.75 0.5 0.5 0.25 1 0
EndParticles
