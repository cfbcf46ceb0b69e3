// POV-Ray 3.7 scene written by furnace 0.1.0 (furnace export --to povray) from
// scenes/whitted-spheres.json (scene SHA-256 1f64722a7798eb9eb2567042278600ccb989ce385d4c292396914ca8a096f337).
// Render: povray +I<this> +O<out.exr> +FE +W2048 +H2048 -A -J -D -V +Q9 (256 x 256 image, 8 x supersampled; box-average each 8 x 8 block)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 64 adc_bailout 0 ambient_light rgb 0 }
camera { perspective location <0, 1.3, -4.5> direction <0.0456646198, -0.0913292397, 1.3699386> up <0.00221484486, 0.997787608, 0.0664453457> right <-0.999444907, 0, 0.0333148302> }
light_source { <-3, 6, -3> color rgb <1305446.36, 1305446.36, 1218416.6> fade_distance 0.0023422692 fade_power 2 }
light_source { <4, 4, -1.5> color rgb <348119.028, 348119.028, 406138.867> fade_distance 0.0023422692 fade_power 2 }
background { color rgb <0.25, 0.45, 0.85> }
// material floor (diffuse)
#declare M0 = material { texture { pigment { checker color rgb <0.8, 0.08, 0.04> color rgb <0.85, 0.75, 0.1> scale 1 } finish { ambient 0 emission 0 diffuse 1 brilliance 1 specular 0 phong 0 reflection 0 } } }
// material mirror (mirror)
#declare M1 = material { texture { pigment { color rgb 0 } finish { ambient 0 emission 0 diffuse 0 specular 0 phong 0 reflection { color rgb <0.9, 0.9, 0.9> } } } }
// material glass (dielectric)
#declare M2 = material { texture { pigment { color rgbf 1 } finish { ambient 0 emission 0 diffuse 0 specular 0 phong 0 reflection { 0, 1 fresnel on } conserve_energy } } interior { ior 1.5 } }
// floor
mesh2 { vertex_vectors { 4,
  <-6, -0.25, -6>,
  <-6, -0.25, 14>,
  <6, -0.25, 14>,
  <6, -0.25, -6> }
  face_indices { 2, <0, 1, 2>, <0, 2, 3> }
  material { M0 } }
// glass sphere
sphere { <-0.45, 0.75, 0.2>, 0.62 material { M2 } }
// mirror sphere
sphere { <0.9, 1, 2.6>, 0.9 material { M1 } }
