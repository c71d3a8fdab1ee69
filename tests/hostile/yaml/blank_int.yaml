sim:
  contact_substeps: "  "
