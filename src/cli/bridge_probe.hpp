// `pelletizer bridge ...`: single liquid-bridge probe (CSV to stdout, optional PNG plot).
#pragma once

// argv[0] = "bridge". Returns 0 on success, 2 on a usage error (message on stderr, nothing on
// stdout), 1 when the plot cannot be drawn (the CSV has then been printed).
int bridge_probe_main(int argc, char** argv);
