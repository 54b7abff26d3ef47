// Coloured lines and lit solids (arrows, build-volume box, brush cursor).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aColor;
layout(location = 2) in vec3 aNormal;

uniform mat4 uViewProjection;

out vec3 vColor;
out vec3 vNormal;
out vec3 vPosition;

void main() {
  vColor = aColor;
  vNormal = aNormal;
  vPosition = aPosition;
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
