// POV-Ray 3.7 scene written by furnace 0.1.0 (furnace export --to povray) from
// scenes/checker-point-light.json (scene SHA-256 bd2a79e49e299bc75fe35b042faee901b46a49956eb1a7518c3d107b4f743b88).
// Render: povray +I<this> +O<out.exr> +FE +W1024 +H768 -A -J -D -V +Q9 (128 x 96 image, 8 x supersampled; box-average each 8 x 8 block)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 64 adc_bailout 0 ambient_light rgb 0 }
camera { perspective location <0, 2, -6> direction <0, -0.333180577, 1.33272231> up <0, 0.9701425, 0.242535625> right <-1.33333333, 0, 0> }
light_source { <3, 6, -3> color rgb <2567015.21, 2310313.69, 1925261.41> fade_distance 0.00157480157 fade_power 2 }
background { color rgb <0, 0, 0> }
// material floor (diffuse)
#declare M0 = material { texture { pigment { checker color rgb <0.8, 0.8, 0.8> color rgb <0.2, 0.3, 0.6> scale 1.5 } finish { ambient 0 emission 0 diffuse 1 brilliance 1 specular 0 phong 0 reflection 0 } } }
// material clay (diffuse)
#declare M1 = material { texture { pigment { color rgb <0.7, 0.6, 0.5> } finish { ambient 0 emission 0 diffuse 1 brilliance 1 specular 0 phong 0 reflection 0 } } }
// floor
mesh2 { vertex_vectors { 4,
  <-6, 0.25, -4>,
  <-6, 0.25, 6>,
  <6, 0.25, 6>,
  <6, 0.25, -4> }
  face_indices { 2, <0, 1, 2>, <0, 2, 3> }
  material { M0 } }
// ball
sphere { <0.5, 1.25, 0.3>, 1 material { M1 } }
