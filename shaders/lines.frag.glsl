in vec3 vColor;
in vec3 vNormal;
in vec3 vPosition;

uniform int uLit;   // 1 for solids (arrows), 0 for lines
uniform vec3 uEye;

out vec4 fragColor;

void main() {
  vec3 color = vColor;
  if (uLit != 0) {
    vec3 n = normalize(vNormal);
    float diffuse = abs(dot(n, normalize(uEye - vPosition)));
    color *= 0.35 + 0.65 * diffuse;
  }
  fragColor = vec4(color, 1.0);
}
