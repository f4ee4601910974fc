// The solver of the design card (DESIGN §4.4).
int g();
