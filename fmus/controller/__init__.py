"""FMI glue generators of the controller FMU: the variable table and the XML descriptions."""
