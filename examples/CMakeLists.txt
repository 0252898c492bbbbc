# examples are added per program
