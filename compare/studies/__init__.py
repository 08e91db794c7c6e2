"""The paper's parametric studies (Figs 5-15) regenerated: what each runs (`compute`) and
its claims judged against the paper's numbers (`judge`); `compare.render.studies_page`
draws and words them."""

#: the studies' names, in the order of the paper's figures (`compute.STUDIES` registers each;
#: the command line lists them without importing the solvers)
NAMES = ("fig5", "fig6_7", "fig8", "fig9_10", "fig11", "fig12", "fig13", "fig14", "fig15")
