// Prepended (after the #version line) to every shader by GlProgram, so the
// heat-map colour scale is one function for the surface and the legend.

// Displacement heat map: dark blue (0) -> cyan -> yellow -> red (1).
vec3 heatColor(float t) {
  t = clamp(t, 0.0, 1.0);
  vec3 c0 = vec3(0.05, 0.10, 0.55);
  vec3 c1 = vec3(0.10, 0.75, 0.85);
  vec3 c2 = vec3(0.95, 0.90, 0.20);
  vec3 c3 = vec3(0.85, 0.10, 0.08);
  if (t < 1.0 / 3.0) return mix(c0, c1, t * 3.0);
  if (t < 2.0 / 3.0) return mix(c1, c2, t * 3.0 - 1.0);
  return mix(c2, c3, t * 3.0 - 2.0);
}
