// Heat-map legend: a screen-space bar, t runs 0..1 from bottom to top.
layout(location = 0) in vec2 aPosition;  // normalized device coordinates
layout(location = 1) in float aT;

out float vT;

void main() {
  vT = aT;
  gl_Position = vec4(aPosition, 0.0, 1.0);
}
