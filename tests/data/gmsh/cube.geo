// Unit cube of a few tetrahedra with physical groups: the source of tests/data/gmsh/cube_*.msh
// (gmsh -3 cube.geo -format msh41 -o cube_41.msh, and msh22 -o cube_22.msh).
lc = 2;
Point(1) = {0, 0, 0, lc};
Point(2) = {1, 0, 0, lc};
Point(3) = {1, 1, 0, lc};
Point(4) = {0, 1, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
out[] = Extrude {0, 0, 1} { Surface{1}; };
Physical Volume("solid") = {out[1]};
Physical Surface("zmin") = {1};
Physical Surface("zmax") = {out[0]};
Physical Point("origin") = {1};
