#include <cstdio>
int main() { std::puts("lincov"); return 0; }
