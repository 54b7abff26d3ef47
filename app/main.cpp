#include <cstdio>
int main() { std::puts("parting"); return 0; }
