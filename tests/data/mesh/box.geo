SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Mesh.MeshSizeMax = 0.5;
Physical Volume("tank", 3) = {1};
Physical Surface("bottom", 7) = {5};
