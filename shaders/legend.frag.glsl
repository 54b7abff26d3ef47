in float vT;
out vec4 fragColor;

void main() { fragColor = vec4(heatColor(vT), 1.0); }
