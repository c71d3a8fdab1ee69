release.: 15
