// pelletizer: command-line entry point (subcommands dispatch here).
#include <cstdio>
int main() { std::puts("pelletizer: under construction"); return 0; }
