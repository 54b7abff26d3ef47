// Surface pass, vertex stage. Vertices are unshared (three per face, in face
// order), so gl_VertexID / 3 is the face: the face's packed word (part, seam
// edges, flags) comes from a buffer texture, so per-face colours change
// without re-uploading vertices, and the exploded view moves each face along
// its part's direction (a vertex on a seam belongs to two parts, so shared
// vertices could not carry the offset). No geometry stage: llvmpipe runs
// those slowly, and this keeps 400k-face frames cheap.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in float aScalar;

uniform usamplerBuffer uFaceData;   // per face: FaceBits word
uniform isamplerBuffer uSourceFace; // per proxy face: the original face it stands for (uProxy only)
uniform int uProxy;                 // 1: drawing the motion proxy (render/display_proxy.h)
uniform samplerBuffer uPartOffset;  // per part: xyz offset of the exploded view
uniform mat4 uViewProjection;

// The partial pass (Renderer::drawSurface) redraws changed faces over the
// last pass and relies on them landing on exactly the same depth.
invariant gl_Position;

out vec3 gPosition;
out vec3 gNormal;
out float gScalar;
out vec3 gBarycentric;
flat out uint gFaceWord;

void main() {
  int face = gl_VertexID / 3, corner = gl_VertexID - 3 * face;
  uint word = texelFetch(uFaceData, uProxy != 0 ? texelFetch(uSourceFace, face).r : face).r;
  uint part = word & 0xFFFFu;
  vec3 offset = part == 0xFFFFu ? vec3(0.0) : texelFetch(uPartOffset, int(part)).xyz;
  gPosition = aPosition + offset;
  gNormal = aNormal;
  gScalar = aScalar;
  gBarycentric = vec3(corner == 0, corner == 1, corner == 2);
  gFaceWord = word;
  gl_Position = uViewProjection * vec4(gPosition, 1.0);
}
