1 nan
