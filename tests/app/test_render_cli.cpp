// placeholder until the render CLI tests land
