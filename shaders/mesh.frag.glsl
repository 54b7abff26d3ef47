// Surface pass, fragment stage: part colour (or heat map), (C1) violation
// highlight, painted-constraint overlays, headlight shading, and seams and
// wireframe drawn from barycentric distances (constant width in pixels, no
// extra line geometry, and they follow the exploded view for free).
in vec3 gPosition;
in vec3 gNormal;
in float gScalar;
in vec3 gBarycentric;
flat in uint gFaceWord;

uniform samplerBuffer uPartColor;  // per part: rgb
uniform vec3 uEye;
uniform int uFlat;
uniform int uWireframe;
uniform int uSeams;
uniform int uOverlays;
uniform int uViolations;
uniform int uHeatMap;
uniform float uHeatMax;
uniform int uSelectedPart;

out vec4 fragColor;

const uint kNoPart = 0xFFFFu;
const uint kViolating = 1u << 16;
const uint kNoSeam = 1u << 17;
const uint kNoDeform = 1u << 18;
const uint kSeam0 = 1u << 19;
const uint kHighlight = 1u << 22;

void main() {
  uint part = gFaceWord & 0xFFFFu;
  vec3 base = part == kNoPart ? vec3(0.78) : texelFetch(uPartColor, int(part)).rgb;
  if (uHeatMap != 0) base = heatColor(gScalar / max(uHeatMax, 1e-30));
  if (uSelectedPart >= 0 && part != uint(uSelectedPart)) base = mix(base, vec3(0.55), 0.65);
  if (uViolations != 0 && (gFaceWord & kViolating) != 0u) base = vec3(0.92, 0.08, 0.08);
  if (uOverlays != 0) {
    // Stripes keep the part colour readable under the overlay.
    float stripe = mod(gl_FragCoord.x + gl_FragCoord.y, 10.0) < 5.0 ? 1.0 : 0.6;
    if ((gFaceWord & kNoSeam) != 0u) base = mix(base, vec3(0.0, 0.95, 1.0), 0.7 * stripe);
    if ((gFaceWord & kNoDeform) != 0u) base = mix(base, vec3(1.0, 0.2, 0.9), 0.7 * stripe);
  }
  if ((gFaceWord & kHighlight) != 0u) base = mix(base, vec3(1.0, 1.0, 0.0), 0.8);

  // Flat normal from screen-space derivatives of the position (no geometry stage).
  vec3 flatNormal = normalize(cross(dFdx(gPosition), dFdy(gPosition)));
  if (dot(flatNormal, gNormal) < 0.0) flatNormal = -flatNormal;
  vec3 n = normalize(uFlat != 0 ? flatNormal : gNormal);
  vec3 toEye = normalize(uEye - gPosition);
  float facing = dot(n, toEye);
  if (!gl_FrontFacing) { n = -n; facing = -facing; base *= 0.45; }  // inside of an open mesh
  float diffuse = max(facing, 0.0);
  float specular = pow(max(dot(reflect(-toEye, n), toEye), 0.0), 40.0);
  vec3 color = base * (0.28 + 0.72 * diffuse) + vec3(0.12 * specular);

  vec3 pixels = gBarycentric / max(fwidth(gBarycentric), vec3(1e-6));  // distance to each edge in pixels
  if (uWireframe != 0 && min(pixels.x, min(pixels.y, pixels.z)) < 0.8) color = mix(color, vec3(0.08), 0.7);
  if (uSeams != 0) {
    // Edge k runs from vertex k to k+1; its distance is the barycentric of vertex k+2.
    for (int k = 0; k < 3; ++k) {
      float d = k == 0 ? pixels.z : (k == 1 ? pixels.x : pixels.y);
      if ((gFaceWord & (kSeam0 << uint(k))) != 0u && d < 1.6) color = vec3(0.03, 0.03, 0.03);
    }
  }
  fragColor = vec4(color, 1.0);
}
